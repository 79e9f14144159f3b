# Foot and shank parameters of the subject of gait 'sm2019_2014015_c5' (67 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.39643
shank_mass_kg: 3.30478
foot_length_m: 0.1171
shank_length_m: 0.344376
foot_inertia_kg_m2: 0.00559706
shank_inertia_kg_m2: 0.0292154
foot_cm_along_m: 0.06287
foot_cm_normal_m: -0.00362042
shank_cm_along_m: 0.194853
shank_cm_normal_m: 0.0
