# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014031_c4; leg parameters: sm2019_2014031_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.270 N·m (data M_GRF rms 13.84 N·m); e_Fx,rms = 12.33 N (28.6 % of the data's rms); e_Fy,rms = 83.53 N (19.0 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 27.4 mm below its height at heel strike, swing clearance ankle 9.0 mm
toe_threshold_y_m: 0.03455042236870471
ankle_threshold_y_m: 0.08711259317730044
toe_stiffness_x_n_m: 18755.610812086263
toe_stiffness_y_n_m: 58894.052792859475
ankle_stiffness_x_n_m: 4048.2340639406398
ankle_stiffness_y_n_m: 65437.28894300366
toe_damping_x_ns_m: 240.7963256765477
toe_damping_y_ns_m: 1474.2380364148412
ankle_damping_x_ns_m: 11.952542580758088
ankle_damping_y_ns_m: 176.6765359632456
blend_gain_1_m: 5.040539616702513
blend_offset_m: -0.10806717878006789
ground_y_m: -0.002
heel_cop_offset_m: 0.008227224324622159
toe_cop_offset_m: 0.033442766351155735
toe_contact_after_heel: true
