# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c4; leg parameters: sm2019_2014029_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.281 N·m (data M_GRF rms 23.72 N·m); e_Fx,rms = 41.05 N (60.1 % of the data's rms); e_Fy,rms = 84.52 N (14.2 % of the data's rms); impulse -1.6 % of the data's (546.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 10.7 mm below its height at heel strike, swing clearance ankle 7.2 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03525672213810102
ankle_threshold_y_m: 0.0908948182074821
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 72323.63882524395
ankle_stiffness_x_n_m: 5117.285016455615
ankle_stiffness_y_n_m: 82927.28792178791
toe_damping_x_ns_m: 132.20961858173968
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 849.2840792184224
blend_gain_1_m: 3.0858958247709447
blend_offset_m: -0.10061170294002642
ground_y_m: -0.002
heel_cop_offset_m: 0.07864570872292688
toe_cop_offset_m: 0.07509330807230048
toe_contact_after_heel: true
