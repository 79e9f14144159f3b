# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c1_left; leg parameters: sm2019_2014001_c1_left_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 1.268 N·m (data M_GRF rms 3.47 N·m); e_Fx,rms = 22.08 N (76.8 % of the data's rms); e_Fy,rms = 54.56 N (12.3 % of the data's rms); impulse -2.2 % of the data's (838.5 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 20.7 mm below its height at heel strike, swing clearance ankle 9.9 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.042441115232274625
ankle_threshold_y_m: 0.07654192362472692
toe_stiffness_x_n_m: 2148.7965166803483
toe_stiffness_y_n_m: 34838.75554849342
ankle_stiffness_x_n_m: 2328.0334514438455
ankle_stiffness_y_n_m: 61742.33615710595
toe_damping_x_ns_m: 205.4172300628585
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 65.54292569793937
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 5.959853280446662
blend_offset_m: -0.06612494694012125
ground_y_m: -0.002
heel_cop_offset_m: 0.07212282259784628
toe_cop_offset_m: 0.04606582227310743
toe_contact_after_heel: true
