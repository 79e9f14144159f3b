# Foot + shank constants of the thesis's HuMoD subject (Table 3.4), mirrored into the project
# frame (x forward, y up): the thesis's frame has x against the walking direction, so the normal
# CM offsets change sign (eta -> -eta); all other values are as printed.
# Thesis values: eta_CM1 = -0.032 m, eta_CM2 = -0.0206 m.
foot_mass_kg: 1.0058         # m1
shank_mass_kg: 4.0370        # m2
foot_length_m: 0.1607        # l1: toe joint G1 -> ankle G2
shank_length_m: 0.4344       # l2: ankle G2 -> knee G3
foot_inertia_kg_m2: 0.006    # J1 about the foot CM
shank_inertia_kg_m2: 0.0582  # J2 about the shank CM
foot_cm_along_m: 0.0607      # zeta_CM1 (from G1 toward G2)
foot_cm_normal_m: 0.032      # eta_CM1 (mirrored): CM below the toe->ankle line
shank_cm_along_m: 0.253      # zeta_CM2 (from G2 toward G3)
shank_cm_normal_m: 0.0206    # eta_CM2 (mirrored): CM behind the ankle->knee line
knee_friction_nms: 1.0       # beta_eq (assumed in the thesis)
gravity_m_s2: 9.81           # g
