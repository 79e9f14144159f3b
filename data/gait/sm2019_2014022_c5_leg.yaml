# Foot and shank parameters of the subject of gait 'sm2019_2014022_c5' (59.8 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.24637
shank_mass_kg: 2.94964
foot_length_m: 0.128564
shank_length_m: 0.395367
foot_inertia_kg_m2: 0.00602158
shank_inertia_kg_m2: 0.0343695
foot_cm_along_m: 0.0690249
foot_cm_normal_m: -0.00397485
shank_cm_along_m: 0.223705
shank_cm_normal_m: 0.0
