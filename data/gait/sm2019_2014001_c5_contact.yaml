# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c5; leg parameters: sm2019_2014001_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 7.961 N·m (data M_GRF rms 24.89 N·m); e_Fx,rms = 63.25 N (72.0 % of the data's rms); e_Fy,rms = 101.05 N (21.8 % of the data's rms); impulse -3.1 % of the data's (247.2 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 10.0 mm below its height at heel strike, swing clearance ankle 5.8 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.06556930105110673
ankle_threshold_y_m: 0.0795736729993448
toe_stiffness_x_n_m: 5451.004979152649
toe_stiffness_y_n_m: 40785.34951142675
ankle_stiffness_x_n_m: 1755.441387143975
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 193.45822513420794
toe_damping_y_ns_m: 0.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1491.650271329649
blend_gain_1_m: 4.18416123336778
blend_offset_m: -0.3048832834685223
ground_y_m: -0.002
heel_cop_offset_m: 0.07419165786416836
toe_cop_offset_m: 0.09999999871327633
toe_contact_after_heel: true
