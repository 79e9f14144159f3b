# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01_left; leg parameters: opensim_subject01_left_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/6.1/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 7.621 N·m (data M_GRF rms 19.54 N·m); e_Fx,rms = 13.21 N (23.4 % of the data's rms); e_Fy,rms = 140.70 N (29.5 % of the data's rms); impulse -4.6 % of the data's (432.8 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 64.5 mm below its height at heel strike, swing clearance ankle 10.0 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 4 refit(s); the closest of 5 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.06338331505499345
ankle_threshold_y_m: 0.11585436086207415
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 20794.082867186076
ankle_stiffness_x_n_m: 4395.30326294141
ankle_stiffness_y_n_m: 57540.5289507934
toe_damping_x_ns_m: 127.59911931355566
toe_damping_y_ns_m: 2061.7777461949336
ankle_damping_x_ns_m: 37.50285855129258
ankle_damping_y_ns_m: 94.29892522880412
blend_gain_1_m: 2.613887565743108
blend_offset_m: -0.05373095832459246
ground_y_m: -0.0075
heel_cop_offset_m: 0.09999999997312489
toe_cop_offset_m: 0.06367948049246172
toe_contact_after_heel: true
