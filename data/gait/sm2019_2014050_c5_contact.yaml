# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014050_c5; leg parameters: sm2019_2014050_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 2.950 N·m (data M_GRF rms 21.29 N·m); e_Fx,rms = 23.08 N (41.8 % of the data's rms); e_Fy,rms = 99.33 N (23.9 % of the data's rms); impulse -2.1 % of the data's (257.9 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.7 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.04769214525814887
ankle_threshold_y_m: 0.06856240850867515
toe_stiffness_x_n_m: 1037.0505292207517
toe_stiffness_y_n_m: 17813.89077546929
ankle_stiffness_x_n_m: 8810.27925112837
ankle_stiffness_y_n_m: 108437.88578282553
toe_damping_x_ns_m: 79.90043683267585
toe_damping_y_ns_m: 3476.752405657586
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 416.40183775411987
blend_gain_1_m: 4.945605208607679
blend_offset_m: -0.03196824972000968
ground_y_m: -0.002
heel_cop_offset_m: 0.03474943990044986
toe_cop_offset_m: -0.029999999954785764
toe_contact_after_heel: true
