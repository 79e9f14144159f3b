# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c1; leg parameters: sm2019_2014001_c1_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 2.365 N·m (data M_GRF rms 8.23 N·m); e_Fx,rms = 11.55 N (36.4 % of the data's rms); e_Fy,rms = 111.50 N (24.8 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 17.3 mm below its height at heel strike, swing clearance ankle 5.4 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.04681117263505559
ankle_threshold_y_m: 0.07840729288914672
toe_stiffness_x_n_m: 1560.85689650496
toe_stiffness_y_n_m: 22598.41535866114
ankle_stiffness_x_n_m: 3565.830977498622
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 205.9546695147432
toe_damping_y_ns_m: 7312.475857672205
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 309.82061944559166
blend_gain_1_m: 9.953640411770536
blend_offset_m: -0.060644806201728234
ground_y_m: -0.002
heel_cop_offset_m: 0.012122323844757749
toe_cop_offset_m: -3.9614776597581026e-05
toe_contact_after_heel: true
