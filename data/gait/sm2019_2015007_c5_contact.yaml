# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2015007_c5; leg parameters: sm2019_2015007_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.721 N·m (data M_GRF rms 20.36 N·m); e_Fx,rms = 24.14 N (38.6 % of the data's rms); e_Fy,rms = 133.73 N (33.0 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 6.8 mm
toe_threshold_y_m: 0.036621052395948185
ankle_threshold_y_m: 0.07809793887983305
toe_stiffness_x_n_m: 5225.651230007081
toe_stiffness_y_n_m: 28456.390135748476
ankle_stiffness_x_n_m: 13131.92520916018
ankle_stiffness_y_n_m: 93716.5912756019
toe_damping_x_ns_m: 87.74588290139788
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 39.459456256234624
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 5.051100814417116
blend_offset_m: 0.0030896840799496386
ground_y_m: 0.0
heel_cop_offset_m: 0.014160466953246652
toe_cop_offset_m: -0.022489817369402983
toe_contact_after_heel: true
