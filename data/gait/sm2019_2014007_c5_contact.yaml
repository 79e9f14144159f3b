# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c5; leg parameters: sm2019_2014007_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 7.892 N·m (data M_GRF rms 19.08 N·m); e_Fx,rms = 50.44 N (83.1 % of the data's rms); e_Fy,rms = 348.01 N (79.3 % of the data's rms)
# swing clearance above the thresholds: toe 5.4 mm, ankle 1.8 mm
toe_threshold_y_m: 0.0255708555
ankle_threshold_y_m: 0.0736051529
toe_stiffness_x_n_m: 11440.1728
toe_stiffness_y_n_m: 960510.569
ankle_stiffness_x_n_m: 25954.2271
ankle_stiffness_y_n_m: 120776.432
toe_damping_x_ns_m: 0
toe_damping_y_ns_m: 17528.7439
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 0
blend_gain_1_m: 9.38224674
blend_offset_m: 0.0889777283
ground_y_m: -0.002
