# CGB fitted to the right swing of sm2019_2014001_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 67.0 kg); NRMSE θ1/θ2 from toe-off:
# 0.935/0.917. MedSwingEnv(gait='sm2019_2014001_c4', cgb='walker') uses it.
leg_mass_kg: 16.051112656467318
hip_mass_kg: 34.897774687065365
a_m: 0.630108049511224
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.15386791771119585
gravity_m_s2: 9.81
