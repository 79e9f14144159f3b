# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c5; leg parameters: sm2019_2014015_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/15; 1 warm-up cycle(s)
# e_MGRF,rms = 7.363 N·m (data M_GRF rms 16.67 N·m); e_Fx,rms = 65.20 N (92.7 % of the data's rms); e_Fy,rms = 102.41 N (22.8 % of the data's rms); impulse -1.8 % of the data's (329.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 11.2 mm below its height at heel strike, swing clearance ankle 3.9 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s); the closest of 2 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.052903006019570986
ankle_threshold_y_m: 0.0752783318342069
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 28127.300125854214
ankle_stiffness_x_n_m: 12313.627635692426
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 130.10957724699995
toe_damping_y_ns_m: 2139.369076588842
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 3.5636685797788585
blend_offset_m: 0.03463642619403119
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999999273
toe_cop_offset_m: -0.02753700396713781
toe_contact_after_heel: true
