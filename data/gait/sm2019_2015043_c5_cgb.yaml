# CGB fitted to the right swing of sm2019_2015043_c5 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 74.0 kg); NRMSE θ1/θ2 from toe-off:
# 0.942/0.942. MedSwingEnv(gait='sm2019_2015043_c5', cgb='walker') uses it.
leg_mass_kg: 11.171207345784717
hip_mass_kg: 51.65758530843057
a_m: 0.6647850975701107
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.07457905254336981
gravity_m_s2: 9.81
