# CGB fitted to the right swing of sm2019_2014004_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 72.5 kg); NRMSE θ1/θ2 from toe-off:
# 0.912/0.940. MedSwingEnv(gait='sm2019_2014004_c4', cgb='walker') uses it.
leg_mass_kg: 17.36874130737135
hip_mass_kg: 37.7625173852573
a_m: 0.5919148461272121
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.09526442885280678
gravity_m_s2: 9.81
