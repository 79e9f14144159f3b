# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014031_c5; leg parameters: sm2019_2014031_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 4.729 N·m (data M_GRF rms 18.17 N·m); e_Fx,rms = 31.88 N (52.2 % of the data's rms); e_Fy,rms = 91.09 N (20.5 % of the data's rms); impulse -2.1 % of the data's (305.8 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 20.8 mm below its height at heel strike, swing clearance ankle 9.4 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03885399548583751
ankle_threshold_y_m: 0.08648932612977298
toe_stiffness_x_n_m: 17352.8521032664
toe_stiffness_y_n_m: 42254.48460317065
ankle_stiffness_x_n_m: 7752.7434757751425
ankle_stiffness_y_n_m: 81449.56420517391
toe_damping_x_ns_m: 169.64942437113416
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 25.567154457280687
ankle_damping_y_ns_m: 290.29775329585345
blend_gain_1_m: 4.338830454787201
blend_offset_m: -0.02938621671013848
ground_y_m: -0.002
heel_cop_offset_m: 0.03662866158911099
toe_cop_offset_m: -0.005157441970391381
toe_contact_after_heel: true
