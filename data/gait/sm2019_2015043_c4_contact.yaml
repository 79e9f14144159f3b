# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2015043_c4; leg parameters: sm2019_2015043_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/3/2; 1 warm-up cycle(s)
# e_MGRF,rms = 4.199 N·m (data M_GRF rms 8.69 N·m); e_Fx,rms = 38.67 N (89.9 % of the data's rms); e_Fy,rms = 163.90 N (33.2 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 20.0 mm below its height at heel strike, swing clearance ankle 1.1 mm
toe_threshold_y_m: 0.043543413164769756
ankle_threshold_y_m: 0.08805823115976072
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 54690.80655473437
ankle_stiffness_x_n_m: 19348.035433969933
ankle_stiffness_y_n_m: 0.0
toe_damping_x_ns_m: 47.25668002626934
toe_damping_y_ns_m: 87534.57828243542
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 4.665860810620474
blend_offset_m: -0.0806322817180197
ground_y_m: 0.0
heel_cop_offset_m: 0.09999999995786904
toe_cop_offset_m: 0.09999982115164105
toe_contact_after_heel: true
