# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c4; leg parameters: sm2019_2014004_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.392 N·m (data M_GRF rms 15.27 N·m); e_Fx,rms = 39.47 N (69.1 % of the data's rms); e_Fy,rms = 140.71 N (29.8 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 23.8 mm below its height at heel strike, swing clearance ankle 1.6 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.039490977161797725
ankle_threshold_y_m: 0.07698254867672678
toe_stiffness_x_n_m: 1421.7969369798739
toe_stiffness_y_n_m: 53033.8983170567
ankle_stiffness_x_n_m: 7189.906981955217
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 85.58256419715123
toe_damping_y_ns_m: 5862.89965904296
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 6613.298314392622
blend_gain_1_m: 3.5886138764272775
blend_offset_m: -0.06781018431751452
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999985358
toe_cop_offset_m: 0.031105274159348315
toe_contact_after_heel: true
