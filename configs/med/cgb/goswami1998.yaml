# The passive compass-gait walker of Goswami, Thuilot and Espiau (1998): m = 5 kg, m_H = 10 kg,
# a = b = 0.5 m, slope 3 deg, here as virtual gravity on flat ground (phi1 = phi2 = 3 deg).
# It has a stable period-one gait (docs/MODEL-MED.md §2); used by the multi-step mode and the tests.
leg_mass_kg: 5.0
hip_mass_kg: 10.0
a_m: 0.5
leg_length_m: 1.0
phi1_rad: 0.05235987755982988
phi2_rad: 0.05235987755982988
gravity_m_s2: 9.81
