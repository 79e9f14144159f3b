# CGB fitted to the right swing of sm2019_2014031_c5 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 67.19999694824219 kg); NRMSE θ1/θ2 from toe-off:
# 0.950/0.945. MedSwingEnv(gait='sm2019_2014031_c5', cgb='walker') uses it.
leg_mass_kg: 11.899158528882232
hip_mass_kg: 43.40167989047772
a_m: 0.693716896743288
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.07873401469246988
gravity_m_s2: 9.81
