# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c5; leg parameters: sm2019_2014001_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 8.357 N·m (data M_GRF rms 24.89 N·m); e_Fx,rms = 51.89 N (59.0 % of the data's rms); e_Fy,rms = 104.71 N (22.6 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.9 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.06556930428954659
ankle_threshold_y_m: 0.07940538435579689
toe_stiffness_x_n_m: 4159.581611973975
toe_stiffness_y_n_m: 34303.97514556939
ankle_stiffness_x_n_m: 2776.7789222383385
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 151.69204871180224
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1328.3556194108385
blend_gain_1_m: 4.812542184099882
blend_offset_m: -0.2892192933238977
ground_y_m: -0.002
heel_cop_offset_m: 0.06600783070837472
toe_cop_offset_m: 0.09999999477976254
toe_contact_after_heel: true
