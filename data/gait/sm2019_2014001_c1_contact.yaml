# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c1; leg parameters: sm2019_2014001_c1_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/6; 1 warm-up cycle(s)
# e_MGRF,rms = 2.652 N·m (data M_GRF rms 8.23 N·m); e_Fx,rms = 14.23 N (44.8 % of the data's rms); e_Fy,rms = 104.85 N (23.3 % of the data's rms); impulse -4.4 % of the data's (832.8 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 18.9 mm below its height at heel strike, swing clearance ankle 5.4 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.045189257867880944
ankle_threshold_y_m: 0.07840726074352888
toe_stiffness_x_n_m: 1784.648442844821
toe_stiffness_y_n_m: 29830.914510632683
ankle_stiffness_x_n_m: 2905.871380231018
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 220.24146657856934
toe_damping_y_ns_m: 13126.83161620417
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1189.5154974923757
blend_gain_1_m: 8.55105117019765
blend_offset_m: -0.06146749397481094
ground_y_m: -0.002
heel_cop_offset_m: 0.034254498565174166
toe_cop_offset_m: 0.015791395736332346
toe_contact_after_heel: true
