# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c5; leg parameters: sm2019_2014022_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 7.592 N·m (data M_GRF rms 13.95 N·m); e_Fx,rms = 36.94 N (64.5 % of the data's rms); e_Fy,rms = 185.10 N (47.2 % of the data's rms)
# swing clearance above the thresholds: toe 8.2 mm, ankle 4.9 mm
toe_threshold_y_m: 0.0305863055
ankle_threshold_y_m: 0.0757348832
toe_stiffness_x_n_m: 0
toe_stiffness_y_n_m: 62835.9431
ankle_stiffness_x_n_m: 5592.7492
ankle_stiffness_y_n_m: 77142.4754
toe_damping_x_ns_m: 41.3922999
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 690.43964
blend_gain_1_m: 4.75359455
blend_offset_m: -0.0676206361
ground_y_m: -0.002
