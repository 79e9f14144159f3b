# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c4; leg parameters: sm2019_2014022_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/15.6; 1 warm-up cycle(s)
# e_MGRF,rms = 6.454 N·m (data M_GRF rms 11.23 N·m); e_Fx,rms = 45.66 N (89.0 % of the data's rms); e_Fy,rms = 101.96 N (26.1 % of the data's rms); impulse -1.7 % of the data's (318.9 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 23.7 mm below its height at heel strike, swing clearance ankle 1.1 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s); the closest of 2 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.0363515441382016
ankle_threshold_y_m: 0.06944606937643266
toe_stiffness_x_n_m: 701.7410426744557
toe_stiffness_y_n_m: 87869.99062861592
ankle_stiffness_x_n_m: 3264.0039457019166
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 135.3734701644063
toe_damping_y_ns_m: 10000.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 120.85802989417049
blend_gain_1_m: 3.201072529944696
blend_offset_m: -0.17549538483000912
ground_y_m: -0.002
heel_cop_offset_m: 0.0999999999999832
toe_cop_offset_m: 0.0999999999648431
toe_contact_after_heel: true
