# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c5; leg parameters: sm2019_2014022_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/4.5/3/10.2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.385 N·m (data M_GRF rms 13.95 N·m); e_Fx,rms = 53.96 N (94.2 % of the data's rms); e_Fy,rms = 86.98 N (22.2 % of the data's rms); impulse -3.2 % of the data's (254.0 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 12.4 mm below its height at heel strike, swing clearance ankle 4.9 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s); the closest of 2 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.053215227299305945
ankle_threshold_y_m: 0.07573489157874591
toe_stiffness_x_n_m: 66.7917212864925
toe_stiffness_y_n_m: 36467.81973373448
ankle_stiffness_x_n_m: 2379.4608824235597
ankle_stiffness_y_n_m: 127370.23079525684
toe_damping_x_ns_m: 184.44261059039727
toe_damping_y_ns_m: 2028.7093440012843
ankle_damping_x_ns_m: 16.177599927423742
ankle_damping_y_ns_m: 318.03176732506483
blend_gain_1_m: 2.5670764665678636
blend_offset_m: -0.30438091449828175
ground_y_m: -0.002
heel_cop_offset_m: 0.09999994599747339
toe_cop_offset_m: 0.09999999924630631
toe_contact_after_heel: true
