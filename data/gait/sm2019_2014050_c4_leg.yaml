# Foot and shank parameters of the subject of gait 'sm2019_2014050_c4' (61.9 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.29014
shank_mass_kg: 3.05322
foot_length_m: 0.12042
shank_length_m: 0.372336
foot_inertia_kg_m2: 0.00546835
shank_inertia_kg_m2: 0.0315523
foot_cm_along_m: 0.0646523
foot_cm_normal_m: -0.00372305
shank_cm_along_m: 0.210673
shank_cm_normal_m: 0.0
