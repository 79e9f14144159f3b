# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014007_c5; leg parameters: sm2019_2014007_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 7.100 N·m (data M_GRF rms 19.08 N·m); e_Fx,rms = 37.04 N (61.0 % of the data's rms); e_Fy,rms = 136.96 N (31.2 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 16.7 mm below its height at heel strike, swing clearance ankle 1.8 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.03990183459115712
ankle_threshold_y_m: 0.07360519209327415
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 73940.72558126568
ankle_stiffness_x_n_m: 8504.421817578428
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 92.56032995082967
toe_damping_y_ns_m: 6541.683184536536
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 3480.3967351996976
blend_gain_1_m: 3.293452265524298
blend_offset_m: -0.1578842280001799
ground_y_m: -0.002
heel_cop_offset_m: 0.09999999999044798
toe_cop_offset_m: 0.09999999995489792
toe_contact_after_heel: true
