# Ground-contact (GRF) model constants of the thesis, Table 3.5 (fitted by hand to HuMoD).
# The heights are HuMoD coordinates (ground at y = 0) and the stiffnesses were tuned to HuMoD's
# marker kinematics: use them with HuMoD data only. The blend constants a1, a2 are the thesis's
# values; the model applies them to x_H - x_G2 (the thesis's x_G2 - x_H mirrored into the
# project frame).
toe_threshold_y_m: 0.03
ankle_threshold_y_m: 0.099
toe_stiffness_x_n_m: 694.9
toe_stiffness_y_n_m: 13782.0
ankle_stiffness_x_n_m: 8634.0
ankle_stiffness_y_n_m: 64851.0
toe_damping_x_ns_m: 1.021e-4
toe_damping_y_ns_m: 997.1
ankle_damping_x_ns_m: 53.30
ankle_damping_y_ns_m: 1.044e-4
blend_gain_1_m: 10.0
blend_offset_m: 0.1
ground_y_m: 0.0
