# CGB fitted to the right swing of sm2019_2014050_c5 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 61.900001525878906 kg); NRMSE θ1/θ2 from toe-off:
# 0.947/0.913. MedSwingEnv(gait='sm2019_2014050_c5', cgb='walker') uses it.
leg_mass_kg: 14.829311909363899
hip_mass_kg: 32.24137770715111
a_m: 0.7133099999999999
leg_length_m: 1.0
phi1_rad: 0.0995324968403982
phi2_rad: 0.1715647984288442
gravity_m_s2: 9.81
