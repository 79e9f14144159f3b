# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c4; leg parameters: sm2019_2014004_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/9; 1 warm-up cycle(s)
# e_MGRF,rms = 5.945 N·m (data M_GRF rms 15.27 N·m); e_Fx,rms = 48.11 N (84.2 % of the data's rms); e_Fy,rms = 135.31 N (28.6 % of the data's rms); impulse -2.7 % of the data's (384.1 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 26.8 mm below its height at heel strike, swing clearance ankle 2.6 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s)
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.03647658669693926
ankle_threshold_y_m: 0.07607353017329774
toe_stiffness_x_n_m: 8483.752574170267
toe_stiffness_y_n_m: 110497.80213111274
ankle_stiffness_x_n_m: 8019.803353773401
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 151.64268883512966
toe_damping_y_ns_m: 18611.297585479
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 56620.89707252843
blend_gain_1_m: 2.8377752333935344
blend_offset_m: -0.14994862087614427
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999960424
toe_cop_offset_m: 0.09449751591498495
toe_contact_after_heel: true
