# Foot and shank parameters of the subject of gait 'sm2019_2015007_c5' (60.2 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.25471
shank_mass_kg: 2.96937
foot_length_m: 0.108484
shank_length_m: 0.367812
foot_inertia_kg_m2: 0.00431615
shank_inertia_kg_m2: 0.0299446
foot_cm_along_m: 0.058244
foot_cm_normal_m: -0.00335402
shank_cm_along_m: 0.208113
shank_cm_normal_m: 0.0
