# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c4; leg parameters: sm2019_2014029_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.955 N·m (data M_GRF rms 23.72 N·m); e_Fx,rms = 31.60 N (46.3 % of the data's rms); e_Fy,rms = 94.58 N (15.9 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.7 mm below its height at heel strike, swing clearance ankle 7.2 mm
toe_threshold_y_m: 0.03525672213810102
ankle_threshold_y_m: 0.09089438054103227
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 63139.98215249156
ankle_stiffness_x_n_m: 8247.49666174266
ankle_stiffness_y_n_m: 81273.1901404319
toe_damping_x_ns_m: 123.5128378562842
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 493.7586202407929
blend_gain_1_m: 3.6893154521402867
blend_offset_m: -0.08238454696029676
ground_y_m: -0.002
heel_cop_offset_m: 0.020588685202118675
toe_cop_offset_m: 0.03688218433446478
toe_contact_after_heel: true
