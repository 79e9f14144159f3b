# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c5; leg parameters: sm2019_2014029_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 5.250 N·m (data M_GRF rms 13.57 N·m); e_Fx,rms = 45.45 N (61.4 % of the data's rms); e_Fy,rms = 159.95 N (27.0 % of the data's rms); impulse -4.2 % of the data's (471.0 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 31.0 mm below its height at heel strike, swing clearance ankle 8.1 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.030909487651084477
ankle_threshold_y_m: 0.09165539875739731
toe_stiffness_x_n_m: 5985.548372348344
toe_stiffness_y_n_m: 68235.45640979575
ankle_stiffness_x_n_m: 8512.909807690668
ankle_stiffness_y_n_m: 118101.37875039934
toe_damping_x_ns_m: 128.86452039954062
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 628.4994608794905
blend_gain_1_m: 4.179736904721729
blend_offset_m: -0.026241353036576327
ground_y_m: -0.002
heel_cop_offset_m: 0.06018999198622427
toe_cop_offset_m: -0.02999942201399551
toe_contact_after_heel: true
