# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c4; leg parameters: sm2019_2014022_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 7.500 N·m (data M_GRF rms 11.23 N·m); e_Fx,rms = 50.71 N (98.8 % of the data's rms); e_Fy,rms = 261.84 N (66.9 % of the data's rms)
# swing clearance above the thresholds: toe 3.2 mm, ankle 1.1 mm
toe_threshold_y_m: 0.0228120539
ankle_threshold_y_m: 0.0694460694
toe_stiffness_x_n_m: 0
toe_stiffness_y_n_m: 440148.115
ankle_stiffness_x_n_m: 4246.21983
ankle_stiffness_y_n_m: 153195.414
toe_damping_x_ns_m: 47.6699128
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 432.647702
blend_gain_1_m: 6.0362422
blend_offset_m: -0.107712499
ground_y_m: -0.002
