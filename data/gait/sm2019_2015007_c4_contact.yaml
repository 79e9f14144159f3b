# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2015007_c4; leg parameters: sm2019_2015007_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 2.697 N·m (data M_GRF rms 13.63 N·m); e_Fx,rms = 14.44 N (36.6 % of the data's rms); e_Fy,rms = 87.65 N (22.4 % of the data's rms); impulse -1.7 % of the data's (299.5 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 7.7 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03141220175619962
ankle_threshold_y_m: 0.0764980288802334
toe_stiffness_x_n_m: 4837.261242942085
toe_stiffness_y_n_m: 37587.920043089995
ankle_stiffness_x_n_m: 4330.83541749339
ankle_stiffness_y_n_m: 77699.85216926516
toe_damping_x_ns_m: 121.57053389771207
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 18.45804098194422
blend_gain_1_m: 6.0388525491116765
blend_offset_m: -0.05781576573299864
ground_y_m: 0.0
heel_cop_offset_m: 0.01878984833374822
toe_cop_offset_m: -0.0001420263321974776
toe_contact_after_heel: true
