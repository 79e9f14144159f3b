# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c4; leg parameters: sm2019_2014007_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.234 N·m (data M_GRF rms 11.38 N·m); e_Fx,rms = 15.84 N (40.8 % of the data's rms); e_Fy,rms = 128.23 N (30.5 % of the data's rms)
# swing clearance above the thresholds: toe 9.7 mm, ankle 5.4 mm
toe_threshold_y_m: 0.0327960814
ankle_threshold_y_m: 0.0762924923
toe_stiffness_x_n_m: 0
toe_stiffness_y_n_m: 90523.129
ankle_stiffness_x_n_m: 6520.47041
ankle_stiffness_y_n_m: 77675.8502
toe_damping_x_ns_m: 45.1136012
toe_damping_y_ns_m: 0
ankle_damping_x_ns_m: 8.09204945
ankle_damping_y_ns_m: 0
blend_gain_1_m: 5.68245031
blend_offset_m: -0.00670310025
ground_y_m: -0.002
