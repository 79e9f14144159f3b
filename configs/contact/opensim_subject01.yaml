# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01; leg parameters: opensim_subject01
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 4.606 N·m (data M_GRF rms 25.95 N·m); e_Fx,rms = 13.30 N (24.4 % of the data's rms); e_Fy,rms = 74.11 N (15.4 % of the data's rms); impulse -1.3 % of the data's (445.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 49.9 mm below its height at heel strike, swing clearance ankle 10.0 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.07426202617928004
ankle_threshold_y_m: 0.10399606395103617
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 27943.938040812707
ankle_stiffness_x_n_m: 10435.250804265239
ankle_stiffness_y_n_m: 50647.79017912401
toe_damping_x_ns_m: 109.02166037044495
toe_damping_y_ns_m: 464.5963454198115
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1359.2709993015267
blend_gain_1_m: 2.443966473315693
blend_offset_m: 0.04206618939080897
ground_y_m: -0.0075
heel_cop_offset_m: 0.09999999995410624
toe_cop_offset_m: 0.09843270580498856
toe_contact_after_heel: true
