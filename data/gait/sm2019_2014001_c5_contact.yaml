# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c5; leg parameters: sm2019_2014001_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 12.858 N·m (data M_GRF rms 24.89 N·m); e_Fx,rms = 75.94 N (86.4 % of the data's rms); e_Fy,rms = 368.00 N (79.4 % of the data's rms)
# swing clearance above the thresholds: toe 0.9 mm, ankle 5.8 mm
toe_threshold_y_m: 0.0248504487
ankle_threshold_y_m: 0.079573673
toe_stiffness_x_n_m: 176869.21
toe_stiffness_y_n_m: 2336464.41
ankle_stiffness_x_n_m: 21737.403
ankle_stiffness_y_n_m: 134781.91
toe_damping_x_ns_m: 121.966073
toe_damping_y_ns_m: 2597.44166
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 544.872365
blend_gain_1_m: 10.7807138
blend_offset_m: 0.016240856
ground_y_m: -0.002
