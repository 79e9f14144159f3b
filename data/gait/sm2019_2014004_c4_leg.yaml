# Foot and shank parameters of the subject of gait 'sm2019_2014004_c4' (72.5 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.51107
shank_mass_kg: 3.57607
foot_length_m: 0.134591
shank_length_m: 0.394417
foot_inertia_kg_m2: 0.00800093
shank_inertia_kg_m2: 0.0414687
foot_cm_along_m: 0.0722607
foot_cm_normal_m: -0.00416119
shank_cm_along_m: 0.223167
shank_cm_normal_m: 0.0
