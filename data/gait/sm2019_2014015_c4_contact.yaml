# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014015_c4; leg parameters: sm2019_2014015_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/9; 1 warm-up cycle(s)
# e_MGRF,rms = 4.844 N·m (data M_GRF rms 10.48 N·m); e_Fx,rms = 37.73 N (60.0 % of the data's rms); e_Fy,rms = 119.73 N (25.6 % of the data's rms); impulse -2.3 % of the data's (418.1 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 32.0 mm below its height at heel strike, swing clearance ankle 5.6 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s); the closest of 2 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.03656534975041305
ankle_threshold_y_m: 0.07865203385135619
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 75273.2730580478
ankle_stiffness_x_n_m: 5867.578652318132
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 105.23896583554534
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 306.2525853331536
blend_gain_1_m: 4.12896163253089
blend_offset_m: 0.049886685255353974
ground_y_m: -0.002
heel_cop_offset_m: 0.07581879468635454
toe_cop_offset_m: -0.011147151914682425
toe_contact_after_heel: true
