# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c4; leg parameters: sm2019_2014001_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 11.698 N·m (data M_GRF rms 24.14 N·m); e_Fx,rms = 48.19 N (72.3 % of the data's rms); e_Fy,rms = 315.81 N (68.5 % of the data's rms)
# swing clearance above the thresholds: toe 1.9 mm, ankle 3.5 mm
toe_threshold_y_m: 0.0250566803
ankle_threshold_y_m: 0.0781848482
toe_stiffness_x_n_m: 0
toe_stiffness_y_n_m: 251472.833
ankle_stiffness_x_n_m: 13620.4771
ankle_stiffness_y_n_m: 246262.587
toe_damping_x_ns_m: 4.90454344
toe_damping_y_ns_m: 8346.16099
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 0
blend_gain_1_m: 9.0618015
blend_offset_m: 0.0327282512
ground_y_m: -0.002
