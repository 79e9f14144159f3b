# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01_left; leg parameters: opensim_subject01_left_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/6.75/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 7.953 N·m (data M_GRF rms 19.54 N·m); e_Fx,rms = 13.28 N (23.5 % of the data's rms); e_Fy,rms = 138.29 N (29.0 % of the data's rms); impulse -4.6 % of the data's (432.8 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 64.5 mm below its height at heel strike, swing clearance ankle 10.0 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 2 refit(s)
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.06338331505499345
ankle_threshold_y_m: 0.1158542782315623
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 21525.932268013843
ankle_stiffness_x_n_m: 4575.157036699351
ankle_stiffness_y_n_m: 56790.1190062225
toe_damping_x_ns_m: 132.1972238050496
toe_damping_y_ns_m: 1933.3315822960244
ankle_damping_x_ns_m: 38.68617801396615
ankle_damping_y_ns_m: 107.63152147368339
blend_gain_1_m: 2.5647436721502954
blend_offset_m: -0.050473018321482474
ground_y_m: -0.0075
heel_cop_offset_m: 0.09999789762292374
toe_cop_offset_m: 0.06054962085936377
toe_contact_after_heel: true
