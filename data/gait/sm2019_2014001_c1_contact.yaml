# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2014001_c1; leg parameters: sm2019_2014001_c1_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights 1/3/3/9; 1 warm-up cycle(s)
# e_MGRF,rms = 2.797 N·m (data M_GRF rms 8.23 N·m); e_Fx,rms = 14.97 N (47.1 % of the data's rms); e_Fy,rms = 100.83 N (22.5 % of the data's rms); impulse -2.6 % of the data's (832.8 N·s per cycle)
# structure: toe contact after heel (roll-over); toe 18.9 mm below its height at heel strike, swing clearance ankle 5.4 mm
# targets F_y <= 30 %, e_MGRF <= 8 N·m, |impulse| <= 5 %: met; weights raised from 1/3/3/6 in 1 refit(s); the closest of 2 fits
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
# vertical dampings bounded by 1e+04 N·s/m
toe_threshold_y_m: 0.045189257867880944
ankle_threshold_y_m: 0.07840731813937053
toe_stiffness_x_n_m: 1662.3152869925584
toe_stiffness_y_n_m: 31786.09956918922
ankle_stiffness_x_n_m: 2808.2151825827796
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 221.51888741528893
toe_damping_y_ns_m: 10000.0
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1811.2285999197945
blend_gain_1_m: 8.188200064209472
blend_offset_m: -0.06190982684186312
ground_y_m: -0.002
heel_cop_offset_m: 0.03976445155159451
toe_cop_offset_m: 0.019838281244739544
toe_contact_after_heel: true
