# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014029_c5; leg parameters: sm2019_2014029_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 4.824 N·m (data M_GRF rms 13.57 N·m); e_Fx,rms = 34.28 N (46.3 % of the data's rms); e_Fy,rms = 180.15 N (30.4 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 28.5 mm below its height at heel strike, swing clearance ankle 8.1 mm
toe_threshold_y_m: 0.03340190696613296
ankle_threshold_y_m: 0.09165539854725198
toe_stiffness_x_n_m: 1558.4985957531385
toe_stiffness_y_n_m: 44417.3223315074
ankle_stiffness_x_n_m: 12394.36184052617
ankle_stiffness_y_n_m: 105055.88931860567
toe_damping_x_ns_m: 75.25199986301739
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 14.026991162677598
ankle_damping_y_ns_m: 203.0892828480415
blend_gain_1_m: 4.468527806824248
blend_offset_m: 0.01183113092847031
ground_y_m: -0.002
heel_cop_offset_m: 0.023851464138699513
toe_cop_offset_m: -0.02999998177674585
toe_contact_after_heel: true
