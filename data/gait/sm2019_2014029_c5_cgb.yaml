# CGB fitted to the right swing of sm2019_2014029_c5 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 89.9000015258789 kg); NRMSE θ1/θ2 from toe-off:
# 0.928/0.927. MedSwingEnv(gait='sm2019_2014029_c5', cgb='walker') uses it.
leg_mass_kg: 14.732854100165197
hip_mass_kg: 60.43429332554851
a_m: 0.6220939810041762
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.08155154762084633
gravity_m_s2: 9.81
