# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014031_c5; leg parameters: sm2019_2014031_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 4.595 N·m (data M_GRF rms 18.17 N·m); e_Fx,rms = 25.47 N (41.7 % of the data's rms); e_Fy,rms = 102.24 N (23.0 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 19.8 mm below its height at heel strike, swing clearance ankle 9.4 mm
toe_threshold_y_m: 0.03987284647791909
ankle_threshold_y_m: 0.08648932612977298
toe_stiffness_x_n_m: 12845.678831127598
toe_stiffness_y_n_m: 33782.160270598906
ankle_stiffness_x_n_m: 11649.586609514232
ankle_stiffness_y_n_m: 77623.52492626905
toe_damping_x_ns_m: 136.46558863605867
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 49.33713075130253
ankle_damping_y_ns_m: 7.354856667192378
blend_gain_1_m: 4.536867640562956
blend_offset_m: 0.009135739163007299
ground_y_m: -0.002
heel_cop_offset_m: 0.012520559859686139
toe_cop_offset_m: -0.020939838659773228
toe_contact_after_heel: true
