# Foot and shank parameters of the subject of gait 'sm2019_2015007_c4' (60.2 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.25471
shank_mass_kg: 2.96937
foot_length_m: 0.107694
shank_length_m: 0.367967
foot_inertia_kg_m2: 0.00425355
shank_inertia_kg_m2: 0.0299699
foot_cm_along_m: 0.05782
foot_cm_normal_m: -0.00332961
shank_cm_along_m: 0.208201
shank_cm_normal_m: 0.0
