# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01; leg parameters: opensim_subject01
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.097 N·m (data M_GRF rms 25.95 N·m); e_Fx,rms = 32.40 N; e_Fy,rms = 161.34 N
# swing clearance above the thresholds: toe 10.0 mm, ankle 10.0 mm
toe_threshold_y_m: 0.0564175569
ankle_threshold_y_m: 0.103996064
toe_stiffness_x_n_m: 3934.77028
toe_stiffness_y_n_m: 50334.4096
ankle_stiffness_x_n_m: 11055.9191
ankle_stiffness_y_n_m: 72530.3711
toe_damping_x_ns_m: 129.34046
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 9.97512184
ankle_damping_y_ns_m: 0
blend_gain_1_m: 3.71545694
blend_offset_m: 0.0224875654
ground_y_m: -0.0075
