# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c4; leg parameters: sm2019_2014022_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/15.6; 1 warm-up cycle(s)
# e_MGRF,rms = 6.279 N·m (data M_GRF rms 11.23 N·m); e_Fx,rms = 45.09 N (87.9 % of the data's rms); e_Fy,rms = 109.54 N (28.0 % of the data's rms); impulse -1.3 % of the data's (318.9 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 25.7 mm below its height at heel strike, swing clearance ankle 1.1 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s)
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.034377139039321575
ankle_threshold_y_m: 0.069446069375742
toe_stiffness_x_n_m: 2200.1639395482425
toe_stiffness_y_n_m: 101267.50539408978
ankle_stiffness_x_n_m: 2688.9198616706476
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 129.93485051786607
toe_damping_y_ns_m: 12340.700647646005
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 3.3595577363077895
blend_offset_m: -0.16720151274107742
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999980777285
toe_cop_offset_m: 0.1
toe_contact_after_heel: true
