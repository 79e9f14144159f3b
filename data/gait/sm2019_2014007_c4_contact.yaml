# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c4; leg parameters: sm2019_2014007_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 3.640 N·m (data M_GRF rms 11.38 N·m); e_Fx,rms = 15.19 N (39.1 % of the data's rms); e_Fy,rms = 91.42 N (21.7 % of the data's rms); impulse -2.5 % of the data's (373.9 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 15.4 mm below its height at heel strike, swing clearance ankle 5.6 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.031768700052923884
ankle_threshold_y_m: 0.07606862168419407
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 150000.0
ankle_stiffness_x_n_m: 6378.463422737458
ankle_stiffness_y_n_m: 99527.40670416386
toe_damping_x_ns_m: 62.151429762280884
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 11.432442539310474
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 5.010044553029488
blend_offset_m: -0.0030888860010938645
ground_y_m: -0.002
heel_cop_offset_m: 0.028426550562763435
toe_cop_offset_m: -0.002122178052311526
toe_contact_after_heel: true
