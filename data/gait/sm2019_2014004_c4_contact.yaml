# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c4; leg parameters: sm2019_2014004_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.951 N·m (data M_GRF rms 15.27 N·m); e_Fx,rms = 45.75 N (80.1 % of the data's rms); e_Fy,rms = 124.70 N (26.4 % of the data's rms); impulse -4.7 % of the data's (384.1 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 27.5 mm below its height at heel strike, swing clearance ankle 1.6 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03569531057637858
ankle_threshold_y_m: 0.07698254867630294
toe_stiffness_x_n_m: 7866.623950677094
toe_stiffness_y_n_m: 95083.74702336712
ankle_stiffness_x_n_m: 6345.595240387723
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 131.50619406064283
toe_damping_y_ns_m: 10000.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 10000.0
blend_gain_1_m: 3.4872348408832927
blend_offset_m: -0.07045900204664349
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999988284022
toe_cop_offset_m: 0.034735573848686196
toe_contact_after_heel: true
