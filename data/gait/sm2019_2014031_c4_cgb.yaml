# CGB fitted to the right swing of sm2019_2014031_c4 (python -m tools.studies.med_walker_cgb --write; exo fit-cgb, criterion angles: Eq. 7,
# Table I's bounds, total mass fixed to the subject's 67.19999694824219 kg); NRMSE θ1/θ2 from toe-off:
# 0.936/0.937. MedSwingEnv(gait='sm2019_2014031_c4', cgb='walker') uses it.
leg_mass_kg: 7.074687533427314
hip_mass_kg: 53.050621881387556
a_m: 0.6724005632334891
leg_length_m: 1.0
phi1_rad: 0.0998237332562007
phi2_rad: 0.108406055835824
gravity_m_s2: 9.81
