# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014031_c4; leg parameters: sm2019_2014031_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 3.374 N·m (data M_GRF rms 13.84 N·m); e_Fx,rms = 15.49 N (35.9 % of the data's rms); e_Fy,rms = 76.29 N (17.3 % of the data's rms); impulse -1.8 % of the data's (342.5 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 27.9 mm below its height at heel strike, swing clearance ankle 9.0 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03411642231649269
ankle_threshold_y_m: 0.08711259317730044
toe_stiffness_x_n_m: 23557.904842171953
toe_stiffness_y_n_m: 70337.59762709183
ankle_stiffness_x_n_m: 3306.82936911138
ankle_stiffness_y_n_m: 69444.23662109136
toe_damping_x_ns_m: 289.5037762725469
toe_damping_y_ns_m: 1866.2030040013344
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 344.5229904215597
blend_gain_1_m: 4.790576075562672
blend_offset_m: -0.12676517702762485
ground_y_m: -0.002
heel_cop_offset_m: 0.016550772002011716
toe_cop_offset_m: 0.052285203300879865
toe_contact_after_heel: true
