# CGB fitted to the right swing of opensim_subject01 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 72.6 kg); NRMSE θ1/θ2 from toe-off:
# 0.941/0.933. MedSwingEnv(gait='opensim_subject01', cgb='walker') uses it.
leg_mass_kg: 12.944340621660297
hip_mass_kg: 46.711318756679404
a_m: 0.38409
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.0905014909228815
gravity_m_s2: 9.81
