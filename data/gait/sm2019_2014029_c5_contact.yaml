# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c5; leg parameters: sm2019_2014029_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.250 N·m (data M_GRF rms 13.57 N·m); e_Fx,rms = 45.44 N (61.4 % of the data's rms); e_Fy,rms = 159.97 N (27.0 % of the data's rms); impulse -4.2 % of the data's (471.0 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 31.0 mm below its height at heel strike, swing clearance ankle 8.1 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.030909487651084477
ankle_threshold_y_m: 0.091655393640734
toe_stiffness_x_n_m: 5987.43295111541
toe_stiffness_y_n_m: 68226.67682515776
ankle_stiffness_x_n_m: 8513.076221015988
ankle_stiffness_y_n_m: 118116.35052842366
toe_damping_x_ns_m: 128.856338114802
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 627.5116939120776
blend_gain_1_m: 4.180979653899334
blend_offset_m: -0.026256680344719008
ground_y_m: -0.002
heel_cop_offset_m: 0.060156634673879134
toe_cop_offset_m: -0.029999999999602196
toe_contact_after_heel: true
