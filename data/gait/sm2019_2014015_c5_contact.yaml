# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c5; leg parameters: sm2019_2014015_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.420 N·m (data M_GRF rms 16.67 N·m); e_Fx,rms = 42.20 N (60.0 % of the data's rms); e_Fy,rms = 143.66 N (31.9 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 3.9 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.054136623716843094
ankle_threshold_y_m: 0.07527833183407014
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 18693.55822559004
ankle_stiffness_x_n_m: 14376.044662667937
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 69.62737578748748
toe_damping_y_ns_m: 3.4742035567007385
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 200.21177352444613
blend_gain_1_m: 4.320106479178849
blend_offset_m: 0.044705499909016795
ground_y_m: -0.002
heel_cop_offset_m: 0.04639889150555927
toe_cop_offset_m: -0.014849151366436388
toe_contact_after_heel: true
