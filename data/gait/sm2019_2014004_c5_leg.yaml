# Foot and shank parameters of the subject of gait 'sm2019_2014004_c5' (72.5 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.51107
shank_mass_kg: 3.57607
foot_length_m: 0.135828
shank_length_m: 0.406493
foot_inertia_kg_m2: 0.00814864
shank_inertia_kg_m2: 0.044047
foot_cm_along_m: 0.0729246
foot_cm_normal_m: -0.00419942
shank_cm_along_m: 0.23
shank_cm_normal_m: 0.0
