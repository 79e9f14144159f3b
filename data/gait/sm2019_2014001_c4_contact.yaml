# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c4; leg parameters: sm2019_2014001_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.905 N·m (data M_GRF rms 24.14 N·m); e_Fx,rms = 48.21 N (72.3 % of the data's rms); e_Fy,rms = 105.66 N (22.9 % of the data's rms); impulse -3.5 % of the data's (328.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 13.1 mm below its height at heel strike, swing clearance ankle 3.5 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.0564625437262493
ankle_threshold_y_m: 0.07818484818909985
toe_stiffness_x_n_m: 129.64176256203444
toe_stiffness_y_n_m: 29200.761421178187
ankle_stiffness_x_n_m: 5465.96005193392
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 93.63911005142303
toe_damping_y_ns_m: 7497.365392490513
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1258.0184421781228
blend_gain_1_m: 3.6481734050119243
blend_offset_m: -0.09041341503836668
ground_y_m: -0.002
heel_cop_offset_m: 0.09999966949440939
toe_cop_offset_m: 0.044258521645836116
toe_contact_after_heel: true
