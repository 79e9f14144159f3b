# CGB fitted to the swing of opensim_subject01 by exo fit-cgb (criterion angles+landing, Eq. 7,
# total mass fixed to 72.6 kg); NRMSE θ1/θ2 from 0 %: 0.967/0.922
leg_mass_kg: 7.26
hip_mass_kg: 58.08
a_m: 0.5418755785656348
leg_length_m: 1.0
phi1_rad: 0.010612027819455371
phi2_rad: 0.006775237553100135
gravity_m_s2: 9.81
