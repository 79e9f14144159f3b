# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014022_c4; leg parameters: sm2019_2014022_c4_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/3/2; 1 warm-up cycle(s)
# e_MGRF,rms = 5.508 N·m (data M_GRF rms 11.23 N·m); e_Fx,rms = 38.94 N (75.9 % of the data's rms); e_Fy,rms = 104.15 N (26.6 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 19.0 mm below its height at heel strike, swing clearance ankle 1.1 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.041110143851102926
ankle_threshold_y_m: 0.06944606937651704
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 47112.0842684064
ankle_stiffness_x_n_m: 4471.094781971287
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 100.2459212903105
toe_damping_y_ns_m: 4322.194036282078
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 4.434573094734564e-13
blend_gain_1_m: 2.9963382334401216
blend_offset_m: -0.15929243039657248
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999994574
toe_cop_offset_m: 0.0999999999663218
toe_contact_after_heel: true
