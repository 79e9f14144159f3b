# Digital-hydraulic actuator, thesis Tables 3.1-3.3 (docs/MODEL.md §2).
# Units are in the key names. Unknown keys and out-of-range values are rejected.
stroke_ab_m: 0.0896          # z1,max
stroke_cd_m: 0.0448          # z2,max
area_a_m2: 5.03e-5           # A_A (bore side)
area_b_m2: 2.20e-5           # A_B (rod side)
area_c_m2: 2.20e-5           # A_C (rod side)
area_d_m2: 5.03e-5           # A_D (bore side)
dead_volume_m3: 1.0e-6       # V0 per chamber: assumed (hoses and valve block; the thesis gives none)
rail_pressures_bar: [1.01325, 200.0]   # p_LP = 1 atm, p_HP
nominal_flow_l_min: 1.5      # Q_nom
nominal_pressure_drop_bar: 35.0        # p_nom
laminar_transition_bar: 0.5  # p_tr: laminar (linear) orifice flow below this pressure drop
air_content: 0.002           # alpha_oil = 0.2 %
polytropic_exponent: 1.4     # kappa
bulk_modulus_slope: 11.4     # s_beta
bulk_modulus_bar: 14000.0    # beta_0
reference_pressure_bar: 1.0  # p0
valve_dead_time_s: 0.002
valve_ramp_time_s: 0.001
min_pressure_bar: 0.01       # cavitation floor
