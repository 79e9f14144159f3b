# CGB fitted to the swing of opensim_subject01 by exo fit-cgb (criterion angles, Eq. 7,
# total mass fixed to 72.6 kg); NRMSE θ1/θ2 from 0 %: 0.941/0.933
leg_mass_kg: 12.944340767749637
hip_mass_kg: 46.71131846450072
a_m: 0.3840900000000053
leg_length_m: 1.0
phi1_rad: 0.05235987755983015
phi2_rad: 0.09050148963761907
gravity_m_s2: 9.81
