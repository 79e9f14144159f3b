# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2015043_c5; leg parameters: sm2019_2015043_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 4.026 N·m (data M_GRF rms 14.81 N·m); e_Fx,rms = 21.79 N (45.3 % of the data's rms); e_Fy,rms = 98.01 N (20.2 % of the data's rms); impulse -3.5 % of the data's (379.1 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 24.1 mm below its height at heel strike, swing clearance ankle 4.3 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.049024933874994514
ankle_threshold_y_m: 0.09326235022604698
toe_stiffness_x_n_m: 1372.1543579357194
toe_stiffness_y_n_m: 41342.85153358744
ankle_stiffness_x_n_m: 10001.001686904474
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 81.00183932003993
toe_damping_y_ns_m: 1021.6391248455653
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 3652.937066869178
blend_gain_1_m: 4.01455174111374
blend_offset_m: 0.06130797717571877
ground_y_m: 0.0
heel_cop_offset_m: 0.09999999975918344
toe_cop_offset_m: 0.017999374304787492
toe_contact_after_heel: true
