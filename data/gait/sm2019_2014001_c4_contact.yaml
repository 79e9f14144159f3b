# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c4; leg parameters: sm2019_2014001_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.500 N·m (data M_GRF rms 24.14 N·m); e_Fx,rms = 38.93 N (58.4 % of the data's rms); e_Fy,rms = 124.40 N (27.0 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 3.5 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.059586296336707194
ankle_threshold_y_m: 0.07818484818909771
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 18386.6542441421
ankle_stiffness_x_n_m: 9340.105136973427
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 61.42315698048956
toe_damping_y_ns_m: 5159.17783392015
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 110.07398830025016
blend_gain_1_m: 4.366749093580939
blend_offset_m: -0.011637563855825511
ground_y_m: -0.002
heel_cop_offset_m: 0.08565953059124856
toe_cop_offset_m: -0.003331673836099167
toe_contact_after_heel: true
