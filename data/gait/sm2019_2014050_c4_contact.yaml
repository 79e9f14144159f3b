# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014050_c4; leg parameters: sm2019_2014050_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.789 N·m (data M_GRF rms 15.76 N·m); e_Fx,rms = 15.41 N (38.0 % of the data's rms); e_Fy,rms = 86.33 N (21.2 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.5 mm
toe_threshold_y_m: 0.03708647999540462
ankle_threshold_y_m: 0.06828527443332355
toe_stiffness_x_n_m: 408.8634212455587
toe_stiffness_y_n_m: 23956.20628008068
ankle_stiffness_x_n_m: 7218.540739779668
ankle_stiffness_y_n_m: 107911.9990321458
toe_damping_x_ns_m: 57.21241820787941
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 189.09347851889856
blend_gain_1_m: 5.026391867092967
blend_offset_m: -0.020801135188633704
ground_y_m: -0.002
heel_cop_offset_m: 0.04188700460735192
toe_cop_offset_m: 0.00883111417829032
toe_contact_after_heel: true
