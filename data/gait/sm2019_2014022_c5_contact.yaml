# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c5; leg parameters: sm2019_2014022_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.812 N·m (data M_GRF rms 13.95 N·m); e_Fx,rms = 33.60 N (58.6 % of the data's rms); e_Fy,rms = 132.10 N (33.7 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 4.9 mm
toe_threshold_y_m: 0.05560823841522675
ankle_threshold_y_m: 0.07573489159017492
toe_stiffness_x_n_m: 404.34722547961474
toe_stiffness_y_n_m: 16646.08006272839
ankle_stiffness_x_n_m: 2246.987746972285
ankle_stiffness_y_n_m: 115218.83149322568
toe_damping_x_ns_m: 85.47500861975816
toe_damping_y_ns_m: 1723.2419895063088
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 691.5006129424208
blend_gain_1_m: 3.9010455697979656
blend_offset_m: -0.15662061336312927
ground_y_m: -0.002
heel_cop_offset_m: 0.05835121212794329
toe_cop_offset_m: 0.0020894685666656533
toe_contact_after_heel: true
