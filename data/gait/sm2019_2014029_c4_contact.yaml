# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c4; leg parameters: sm2019_2014029_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 6.168 N·m (data M_GRF rms 23.72 N·m); e_Fx,rms = 51.50 N (75.4 % of the data's rms); e_Fy,rms = 257.28 N (43.2 % of the data's rms)
# swing clearance above the thresholds: toe 7.3 mm, ankle 7.3 mm
toe_threshold_y_m: 0.0242000136
ankle_threshold_y_m: 0.0907665743
toe_stiffness_x_n_m: 0
toe_stiffness_y_n_m: 126919.095
ankle_stiffness_x_n_m: 13546.0663
ankle_stiffness_y_n_m: 107465.433
toe_damping_x_ns_m: 86.8376206
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 35.2369246
ankle_damping_y_ns_m: 0
blend_gain_1_m: 5.08560702
blend_offset_m: -0.0281638961
ground_y_m: -0.002
