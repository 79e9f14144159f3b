# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c5; leg parameters: sm2019_2014004_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.900 N·m (data M_GRF rms 21.17 N·m); e_Fx,rms = 33.69 N (53.1 % of the data's rms); e_Fy,rms = 118.39 N (25.8 % of the data's rms); impulse -3.6 % of the data's (291.6 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 15.5 mm below its height at heel strike, swing clearance ankle 7.9 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.050898607905575474
ankle_threshold_y_m: 0.0839775632969533
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 23410.142829410346
ankle_stiffness_x_n_m: 8606.200694530558
ankle_stiffness_y_n_m: 120269.45361745627
toe_damping_x_ns_m: 60.577942918221396
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 45.64209052121362
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 4.437861316559557
blend_offset_m: 0.007372240213583122
ground_y_m: -0.002
heel_cop_offset_m: 0.03386702319588217
toe_cop_offset_m: -0.029999999999984317
toe_contact_after_heel: true
