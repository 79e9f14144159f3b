# Initial guess of Kreuk's (2021) grey-box estimation, Table I: m = foot + shank + thigh =
# 1.25 + 3.5 + 8.5 kg, m_H = HAT mass, a = (m_shank 0.28 + m_thigh (0.46 + 0.28)) / m,
# phi = 10 deg (thesis code greyboxEstimation.m, BodyMechParams.m of the NMS model).
leg_mass_kg: 13.25
hip_mass_kg: 53.5
a_m: 0.5487
leg_length_m: 1.0
phi1_rad: 0.1745
phi2_rad: 0.1745
gravity_m_s2: 9.81
