# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c1_left; leg parameters: sm2019_2014001_c1_left_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 1.407 N·m (data M_GRF rms 3.47 N·m); e_Fx,rms = 14.50 N (50.5 % of the data's rms); e_Fy,rms = 77.74 N (17.5 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 19.5 mm below its height at heel strike, swing clearance ankle 9.8 mm
toe_threshold_y_m: 0.043694832765259164
ankle_threshold_y_m: 0.07656616805492825
toe_stiffness_x_n_m: 1530.6073230354225
toe_stiffness_y_n_m: 30592.67714161075
ankle_stiffness_x_n_m: 2899.4446304234098
ankle_stiffness_y_n_m: 49637.17294411654
toe_damping_x_ns_m: 196.26358158537727
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 49.75711527437803
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 6.505510991912822
blend_offset_m: -0.06627056703801687
ground_y_m: -0.002
heel_cop_offset_m: 0.045790578735847014
toe_cop_offset_m: 0.03225820007731034
toe_contact_after_heel: true
