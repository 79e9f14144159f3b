# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c5; leg parameters: sm2019_2014015_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/15; 1 warm-up cycle(s)
# e_MGRF,rms = 7.579 N·m (data M_GRF rms 16.67 N·m); e_Fx,rms = 61.10 N (86.9 % of the data's rms); e_Fy,rms = 100.60 N (22.4 % of the data's rms); impulse -1.6 % of the data's (329.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 14.5 mm below its height at heel strike, swing clearance ankle 3.9 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s)
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.049620589326982156
ankle_threshold_y_m: 0.07527833183420427
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 33187.6954843931
ankle_stiffness_x_n_m: 11395.651732195616
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 121.36346760864068
toe_damping_y_ns_m: 1377.473358200502
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1615.3705207995338
blend_gain_1_m: 3.5749201283160987
blend_offset_m: 0.025187743427455125
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999885678
toe_cop_offset_m: -0.014043330870718143
toe_contact_after_heel: true
