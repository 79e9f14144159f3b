# CGB fitted to the right swing of sm2019_2014029_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 89.9000015258789 kg); NRMSE θ1/θ2 from toe-off:
# 0.891/0.897. MedSwingEnv(gait='sm2019_2014029_c4', cgb='walker') uses it.
leg_mass_kg: 21.537239586693524
hip_mass_kg: 46.82552235249186
a_m: 0.4253066947295424
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.12651054151653435
gravity_m_s2: 9.81
