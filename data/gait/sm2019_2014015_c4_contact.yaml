# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c4; leg parameters: sm2019_2014015_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 4.216 N·m (data M_GRF rms 10.48 N·m); e_Fx,rms = 32.31 N (51.4 % of the data's rms); e_Fy,rms = 140.21 N (30.0 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 27.9 mm below its height at heel strike, swing clearance ankle 5.6 mm
toe_threshold_y_m: 0.04060911474360135
ankle_threshold_y_m: 0.0786520325672857
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 38754.620475223826
ankle_stiffness_x_n_m: 8899.591565261728
ankle_stiffness_y_n_m: 127161.9312670338
toe_damping_x_ns_m: 88.30748032824401
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 209.7728201633928
blend_gain_1_m: 4.271395759487182
blend_offset_m: 0.09407000961034032
ground_y_m: -0.002
heel_cop_offset_m: 0.04487832965673263
toe_cop_offset_m: -0.02999999999990364
toe_contact_after_heel: true
