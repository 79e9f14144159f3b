# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit
# source gait: sm2019_2015043_c5; leg parameters: sm2019_2015043_c5_leg
# kinematics: the rigid toe/ankle chain of the leg model on the reference motion
# objective: F_x, F_y, M_GRF residuals / data RMS, weights 1/2/2; 1 warm-up cycle(s)
# e_MGRF,rms = 3.756 N·m (data M_GRF rms 14.81 N·m); e_Fx,rms = 17.56 N (36.5 % of the data's rms); e_Fy,rms = 106.16 N (21.9 % of the data's rms)
# structure: toe contact after heel (roll-over); toe 22.0 mm below its height at heel strike, swing clearance ankle 4.3 mm
# vertical stiffnesses bounded by 1.5e+05 N/m (heel pad)
toe_threshold_y_m: 0.051181125663191995
ankle_threshold_y_m: 0.09326234862720062
toe_stiffness_x_n_m: 341.45794647588605
toe_stiffness_y_n_m: 32339.939932621328
ankle_stiffness_x_n_m: 12268.594843802397
ankle_stiffness_y_n_m: 150000.0
toe_damping_x_ns_m: 62.487096124803685
toe_damping_y_ns_m: 65.05736682879
ankle_damping_x_ns_m: 0.0
ankle_damping_y_ns_m: 1985.6111438533258
blend_gain_1_m: 4.076362604008461
blend_offset_m: 0.08040826152773067
ground_y_m: 0.0
heel_cop_offset_m: 0.08390296142412164
toe_cop_offset_m: 0.014828779418730263
toe_contact_after_heel: true
