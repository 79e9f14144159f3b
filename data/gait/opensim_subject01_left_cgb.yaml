# CGB fitted to the right swing of opensim_subject01_left (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 72.6 kg); NRMSE θ1/θ2 from toe-off:
# 0.915/0.946. MedSwingEnv(gait='opensim_subject01_left', cgb='walker') uses it.
leg_mass_kg: 7.643189557321226
hip_mass_kg: 57.313620885357544
a_m: 0.5992842482743644
leg_length_m: 1.0
phi1_rad: 0.054840607984004176
phi2_rad: 0.06676426915356032
gravity_m_s2: 9.81
