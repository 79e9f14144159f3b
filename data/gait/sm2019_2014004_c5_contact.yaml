# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014004_c5; leg parameters: sm2019_2014004_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/3/2; 1 warm-up cycle(s)
# e_MGRF,rms = 6.798 N·m (data M_GRF rms 21.17 N·m); e_Fx,rms = 30.60 N (48.3 % of the data's rms); e_Fy,rms = 98.98 N (21.6 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 15.8 mm below its height at heel strike, swing clearance ankle 7.9 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.050557116756833644
ankle_threshold_y_m: 0.0839775632969533
toe_stiffness_x_n_m: 0.0
toe_stiffness_y_n_m: 24910.088742581534
ankle_stiffness_x_n_m: 8632.208650826444
ankle_stiffness_y_n_m: 95566.80555422157
toe_damping_x_ns_m: 57.80677907005841
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 49.066125003222105
ankle_damping_y_ns_m: 0.0
blend_gain_1_m: 4.5067785598250705
blend_offset_m: -0.013501769787612408
ground_y_m: -0.002
heel_cop_offset_m: 0.022194991014783526
toe_cop_offset_m: -0.016389405676726677
toe_contact_after_heel: true
