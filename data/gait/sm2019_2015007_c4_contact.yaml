# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2015007_c4; leg parameters: sm2019_2015007_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 2.706 N·m (data M_GRF rms 13.63 N·m); e_Fx,rms = 12.80 N (32.4 % of the data's rms); e_Fy,rms = 88.05 N (22.5 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 7.7 mm
toe_threshold_y_m: 0.03141220175381407
ankle_threshold_y_m: 0.07649802888018292
toe_stiffness_x_n_m: 4158.669502481665
toe_stiffness_y_n_m: 36386.046897922526
ankle_stiffness_x_n_m: 4649.276534065862
ankle_stiffness_y_n_m: 71234.51501053647
toe_damping_x_ns_m: 108.24375433069126
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 4.289230367544292
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 5.9985587863881955
blend_offset_m: -0.0592133176175241
ground_y_m: 0.0
heel_cop_offset_m: 0.014889384805386882
toe_cop_offset_m: 0.00537995574937962
toe_contact_after_heel: true
