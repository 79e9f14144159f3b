# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c5; leg parameters: sm2019_2014029_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.773 N·m (data M_GRF rms 13.57 N·m); e_Fx,rms = 38.06 N (51.4 % of the data's rms); e_Fy,rms = 191.77 N (32.3 % of the data's rms)
# swing clearance above the thresholds: toe 9.5 mm, ankle 8.1 mm
toe_threshold_y_m: 0.0264488734
ankle_threshold_y_m: 0.0916553988
toe_stiffness_x_n_m: 4668.84516
toe_stiffness_y_n_m: 101498.666
ankle_stiffness_x_n_m: 9066.70435
ankle_stiffness_y_n_m: 80265.1457
toe_damping_x_ns_m: 74.5218011
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 285.556001
blend_gain_1_m: 4.58961186
blend_offset_m: -0.0400402971
ground_y_m: -0.002
