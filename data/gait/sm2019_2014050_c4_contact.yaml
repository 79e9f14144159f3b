# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014050_c4; leg parameters: sm2019_2014050_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 3.867 N·m (data M_GRF rms 15.76 N·m); e_Fx,rms = 17.91 N (44.1 % of the data's rms); e_Fy,rms = 84.14 N (20.6 % of the data's rms); impulse -2.5 % of the data's (305.8 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.5 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03708647976846259
ankle_threshold_y_m: 0.06828527443390366
toe_stiffness_x_n_m: 998.3889333213655
toe_stiffness_y_n_m: 25506.54378174125
ankle_stiffness_x_n_m: 7807.1173824503885
ankle_stiffness_y_n_m: 121199.68428700708
toe_damping_x_ns_m: 72.78620747640144
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 310.7073659222256
blend_gain_1_m: 4.800797721881784
blend_offset_m: -0.013423808338794915
ground_y_m: -0.002
heel_cop_offset_m: 0.04604464584354483
toe_cop_offset_m: -0.0001880759036020153
toe_contact_after_heel: true
