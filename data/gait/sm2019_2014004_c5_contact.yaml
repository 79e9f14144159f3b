# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c5; leg parameters: sm2019_2014004_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 7.419 N·m (data M_GRF rms 21.17 N·m); e_Fx,rms = 38.17 N (60.2 % of the data's rms); e_Fy,rms = 162.66 N (35.5 % of the data's rms)
# swing clearance above the thresholds: toe 8.8 mm, ankle 7.9 mm
toe_threshold_y_m: 0.0328190034
ankle_threshold_y_m: 0.0839765633
toe_stiffness_x_n_m: 17486.3334
toe_stiffness_y_n_m: 86692.0449
ankle_stiffness_x_n_m: 7884.85256
ankle_stiffness_y_n_m: 100505.868
toe_damping_x_ns_m: 54.0339277
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 36.1347114
ankle_damping_y_ns_m: 31.5462534
blend_gain_1_m: 5.60150047
blend_offset_m: -0.025501709
ground_y_m: -0.002
