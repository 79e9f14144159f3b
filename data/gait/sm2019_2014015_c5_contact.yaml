# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c5; leg parameters: sm2019_2014015_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 9.984 N·m (data M_GRF rms 16.67 N·m); e_Fx,rms = 59.69 N (84.9 % of the data's rms); e_Fy,rms = 265.96 N (59.1 % of the data's rms)
# swing clearance above the thresholds: toe 4.8 mm, ankle 3.9 mm
toe_threshold_y_m: 0.0301628103
ankle_threshold_y_m: 0.0752783318
toe_stiffness_x_n_m: 15738.4113
toe_stiffness_y_n_m: 117120.608
ankle_stiffness_x_n_m: 13007.7887
ankle_stiffness_y_n_m: 163306.698
toe_damping_x_ns_m: 85.058724
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 0
blend_gain_1_m: 6.42653098
blend_offset_m: 0.0155875577
ground_y_m: -0.002
