# CGB fitted to the right swing of sm2019_2014007_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 65.0 kg); NRMSE θ1/θ2 from toe-off:
# 0.919/0.926. MedSwingEnv(gait='sm2019_2014007_c4', cgb='walker') uses it.
leg_mass_kg: 15.571974965229488
hip_mass_kg: 33.85605006954103
a_m: 0.6000408496460942
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.082520125540115
gravity_m_s2: 9.81
