# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c5; leg parameters: sm2019_2014007_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/4.5/9; 1 warm-up cycle(s)
# e_MGRF,rms = 7.997 N·m (data M_GRF rms 19.08 N·m); e_Fx,rms = 42.58 N (70.1 % of the data's rms); e_Fy,rms = 128.49 N (29.3 % of the data's rms); impulse -4.3 % of the data's (316.1 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 20.8 mm below its height at heel strike, swing clearance ankle 1.8 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s); the closest of 2 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03579631825711385
ankle_threshold_y_m: 0.07360519209327473
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 142224.92714693476
ankle_stiffness_x_n_m: 7627.308802843505
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 108.09198825240608
toe_damping_y_ns_m: 6656.810873645697
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 9381.61800855995
blend_gain_1_m: 3.073354943713485
blend_offset_m: -0.15070632734152842
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999996481
toe_cop_offset_m: 0.09999999999999457
toe_contact_after_heel: true
