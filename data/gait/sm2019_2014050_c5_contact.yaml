# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014050_c5; leg parameters: sm2019_2014050_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 2.785 N·m (data M_GRF rms 21.29 N·m); e_Fx,rms = 20.74 N (37.6 % of the data's rms); e_Fy,rms = 101.02 N (24.4 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.7 mm
toe_threshold_y_m: 0.047692145644431506
ankle_threshold_y_m: 0.06856240851570375
toe_stiffness_x_n_m: 779.132587138686
toe_stiffness_y_n_m: 16799.754032460703
ankle_stiffness_x_n_m: 8548.066944945534
ankle_stiffness_y_n_m: 98699.87803345187
toe_damping_x_ns_m: 70.6225910458033
toe_damping_y_ns_m: 3675.3905031800887
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 315.927323850234
blend_gain_1_m: 5.012934610905015
blend_offset_m: -0.036108736132799905
ground_y_m: -0.002
heel_cop_offset_m: 0.03455184265360654
toe_cop_offset_m: -0.022387892136917158
toe_contact_after_heel: true
