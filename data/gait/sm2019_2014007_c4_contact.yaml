# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c4; leg parameters: sm2019_2014007_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.550 N·m (data M_GRF rms 11.38 N·m); e_Fx,rms = 14.00 N (36.0 % of the data's rms); e_Fy,rms = 92.12 N (21.9 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 14.4 mm below its height at heel strike, swing clearance ankle 5.4 mm
toe_threshold_y_m: 0.03279508139921203
ankle_threshold_y_m: 0.07629349187459297
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 108010.56079608809
ankle_stiffness_x_n_m: 7167.16092479389
ankle_stiffness_y_n_m: 86596.49825728843
toe_damping_x_ns_m: 66.95125434091455
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 18.208745646052137
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 5.136929311202172
blend_offset_m: -3.235804130656485e-05
ground_y_m: -0.002
heel_cop_offset_m: 0.016938726744274678
toe_cop_offset_m: -0.012208923152555172
toe_contact_after_heel: true
