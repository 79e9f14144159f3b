# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: opensim_subject01; leg parameters: opensim_subject01
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 4.606 N·m (data M_GRF rms 25.95 N·m); e_Fx,rms = 13.30 N (24.4 % of the data's rms); e_Fy,rms = 74.11 N (15.4 % of the data's rms); impulse -1.3 % of the data's (445.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 49.9 mm below its height at heel strike, swing clearance ankle 10.0 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.07426202617928004
ankle_threshold_y_m: 0.10399606396527572
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 27943.303965717034
ankle_stiffness_x_n_m: 10435.255677862768
ankle_stiffness_y_n_m: 50649.794533595006
toe_damping_x_ns_m: 109.01039848991742
toe_damping_y_ns_m: 464.6917063896217
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1359.2377292509714
blend_gain_1_m: 2.4440133169868927
blend_offset_m: 0.04206715883326676
ground_y_m: -0.0075
heel_cop_offset_m: 0.09999997180862996
toe_cop_offset_m: 0.09844242617204887
toe_contact_after_heel: true
