# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c4; leg parameters: sm2019_2014007_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 3.666 N·m (data M_GRF rms 11.38 N·m); e_Fx,rms = 15.17 N (39.0 % of the data's rms); e_Fy,rms = 90.74 N (21.6 % of the data's rms); impulse -2.5 % of the data's (373.9 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 15.4 mm below its height at heel strike, swing clearance ankle 5.6 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.031768700052923884
ankle_threshold_y_m: 0.07606862168419407
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 150000.0
ankle_stiffness_x_n_m: 6257.68314285888
ankle_stiffness_y_n_m: 98982.97086783993
toe_damping_x_ns_m: 66.171289895374
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 7.902365082655336
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 5.225459514944447
blend_offset_m: -0.005133746042763392
ground_y_m: -0.002
heel_cop_offset_m: 0.02213679595776126
toe_cop_offset_m: -0.008326788138999947
toe_contact_after_heel: true
