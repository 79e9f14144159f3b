# CGB fitted to the right swing of sm2019_2014022_c5 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 59.79999923706055 kg); NRMSE θ1/θ2 from toe-off:
# 0.943/0.917. MedSwingEnv(gait='sm2019_2014022_c5', cgb='walker') uses it.
leg_mass_kg: 14.326216785234605
hip_mass_kg: 31.147565666591337
a_m: 0.7133099999999999
leg_length_m: 1.0
phi1_rad: 0.0523598775598299
phi2_rad: 0.10183227513078405
gravity_m_s2: 9.81
