# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c4; leg parameters: sm2019_2014015_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/9; 1 warm-up cycle(s)
# e_MGRF,rms = 4.791 N·m (data M_GRF rms 10.48 N·m); e_Fx,rms = 41.67 N (66.3 % of the data's rms); e_Fy,rms = 114.97 N (24.6 % of the data's rms); impulse -2.9 % of the data's (418.1 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 30.1 mm below its height at heel strike, swing clearance ankle 5.6 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s)
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.03845228325276935
ankle_threshold_y_m: 0.07865194771969376
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 59805.7665097038
ankle_stiffness_x_n_m: 6188.0610837137
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 122.26828704985273
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 414.6157259934773
blend_gain_1_m: 4.215522179934611
blend_offset_m: 0.05404866262328473
ground_y_m: -0.002
heel_cop_offset_m: 0.0710978703350878
toe_cop_offset_m: -0.02835562109479165
toe_contact_after_heel: true
