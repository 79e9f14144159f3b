# CGB fitted to the right swing of sm2019_2014050_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 61.900001525878906 kg); NRMSE θ1/θ2 from toe-off:
# 0.929/0.933. MedSwingEnv(gait='sm2019_2014050_c4', cgb='walker') uses it.
leg_mass_kg: 11.415524431816719
hip_mass_kg: 39.068952662245465
a_m: 0.6969316510765651
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.0859741335331825
gravity_m_s2: 9.81
