# CGB fitted to the right swing of sm2019_2015007_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 60.20000076293945 kg); NRMSE θ1/θ2 from toe-off:
# 0.942/0.938. MedSwingEnv(gait='sm2019_2015007_c4', cgb='walker') uses it.
leg_mass_kg: 12.16400168730484
hip_mass_kg: 35.871997388329774
a_m: 0.7133099999999999
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.06826483369734154
gravity_m_s2: 9.81
