# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c5; leg parameters: sm2019_2014004_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.911 N·m (data M_GRF rms 21.17 N·m); e_Fx,rms = 33.73 N (53.2 % of the data's rms); e_Fy,rms = 118.03 N (25.7 % of the data's rms); impulse -3.6 % of the data's (291.6 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 15.5 mm below its height at heel strike, swing clearance ankle 7.9 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.050900967486198226
ankle_threshold_y_m: 0.0839775632969533
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 23440.698850487548
ankle_stiffness_x_n_m: 8463.04484491335
ankle_stiffness_y_n_m: 119845.189408686
toe_damping_x_ns_m: 60.68678628012256
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 44.39108949295311
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 4.458616672173797
blend_offset_m: 0.005666342047769156
ground_y_m: -0.002
heel_cop_offset_m: 0.033584900865291756
toe_cop_offset_m: -0.02991818721796026
toe_contact_after_heel: true
