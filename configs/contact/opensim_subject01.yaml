# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01; leg parameters: opensim_subject01
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.101 N·m (data M_GRF rms 25.95 N·m); e_Fx,rms = 32.41 N; e_Fy,rms = 161.39 N
# swing clearance above the thresholds: toe 10.0 mm, ankle 10.0 mm
toe_threshold_y_m: 0.0564175569
ankle_threshold_y_m: 0.103996064
toe_stiffness_x_n_m: 3910.20584
toe_stiffness_y_n_m: 50303.8479
ankle_stiffness_x_n_m: 11333.7102
ankle_stiffness_y_n_m: 72660.3016
toe_damping_x_ns_m: 129.471481
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 30.2064276
ankle_damping_y_ns_m: 0
blend_gain_1_m: 3.73859987
blend_offset_m: 0.02138314
ground_y_m: -0.0075
