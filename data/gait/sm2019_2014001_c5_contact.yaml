# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c5; leg parameters: sm2019_2014001_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 7.961 N·m (data M_GRF rms 24.89 N·m); e_Fx,rms = 63.25 N (72.0 % of the data's rms); e_Fy,rms = 101.06 N (21.8 % of the data's rms); impulse -3.1 % of the data's (247.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.8 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.06556930428815008
ankle_threshold_y_m: 0.0795736730053871
toe_stiffness_x_n_m: 5451.14156451295
toe_stiffness_y_n_m: 40785.224621093024
ankle_stiffness_x_n_m: 1755.3987393511104
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 193.45923042146117
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1491.583953280661
blend_gain_1_m: 4.183989069783573
blend_offset_m: -0.3048839521617874
ground_y_m: -0.002
heel_cop_offset_m: 0.074194883641786
toe_cop_offset_m: 0.1
toe_contact_after_heel: true
