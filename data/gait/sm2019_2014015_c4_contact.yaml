# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c4; leg parameters: sm2019_2014015_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 4.850 N·m (data M_GRF rms 10.48 N·m); e_Fx,rms = 34.44 N (54.8 % of the data's rms); e_Fy,rms = 163.49 N (34.9 % of the data's rms)
# swing clearance above the thresholds: toe 7.9 mm, ankle 5.6 mm
toe_threshold_y_m: 0.0343075635
ankle_threshold_y_m: 0.0786520339
toe_stiffness_x_n_m: 712.340374
toe_stiffness_y_n_m: 88592.6607
ankle_stiffness_x_n_m: 6021.54825
ankle_stiffness_y_n_m: 74985.6849
toe_damping_x_ns_m: 70.6997108
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 33.533862
blend_gain_1_m: 4.68323611
blend_offset_m: 0.0270471403
ground_y_m: -0.002
