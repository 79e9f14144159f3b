# Compass-gait biped identified by Kreuk (2021), Table II (grey-box fit on 3D NMS simulation data).
# L = 1 m fixed (thesis §II-D); g0 = 9.81 m/s^2 (thesis code, setupParamsStruct.m).
# m sits on its lower bound and phi2 on its lower bound: the mass scale is not identifiable (docs/MODEL-MED.md §9).
leg_mass_kg: 9.28
hip_mass_kg: 37.7
a_m: 0.68
leg_length_m: 1.0
phi1_rad: 0.098
phi2_rad: 0.0524
gravity_m_s2: 9.81
