# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01_left; leg parameters: opensim_subject01_left_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.005 N·m (data M_GRF rms 19.54 N·m); e_Fx,rms = 14.31 N (25.3 % of the data's rms); e_Fy,rms = 166.97 N (35.0 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 64.6 mm below its height at heel strike, swing clearance ankle 10.0 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.0633224648301323
ankle_threshold_y_m: 0.11585436086188539
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 14296.978005687988
ankle_stiffness_x_n_m: 4398.090541443736
ankle_stiffness_y_n_m: 61057.67613738428
toe_damping_x_ns_m: 97.57743500097259
toe_damping_y_ns_m: 1886.635476347197
ankle_damping_x_ns_m: 40.98155930233182
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 3.019840661069595
blend_offset_m: -0.019237623044025546
ground_y_m: -0.0075
heel_cop_offset_m: 0.0980604821970765
toe_cop_offset_m: 0.04426394333334173
toe_contact_after_heel: true
