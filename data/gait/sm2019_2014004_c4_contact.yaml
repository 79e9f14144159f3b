# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c4; leg parameters: sm2019_2014004_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/1/2; 1 warm-up cycle(s)
# e_MGRF,rms = 8.739 N·m (data M_GRF rms 15.27 N·m); e_Fx,rms = 48.89 N (85.6 % of the data's rms); e_Fy,rms = 313.05 N (66.2 % of the data's rms)
# swing clearance above the thresholds: toe 4.7 mm, ankle 1.6 mm
toe_threshold_y_m: 0.0273324979
ankle_threshold_y_m: 0.0769825487
toe_stiffness_x_n_m: 0
toe_stiffness_y_n_m: 82619.6955
ankle_stiffness_x_n_m: 13815.5855
ankle_stiffness_y_n_m: 242954.164
toe_damping_x_ns_m: 13.8960785
toe_damping_y_ns_m: 36398.3205
ankle_damping_x_ns_m: 0
ankle_damping_y_ns_m: 0
blend_gain_1_m: 7.05448619
blend_offset_m: -0.00423895981
ground_y_m: -0.002
