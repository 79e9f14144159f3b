# Foot and shank parameters of the subject of gait 'sm2019_2015043_c5' (74 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.54233
shank_mass_kg: 3.65006
foot_length_m: 0.125738
shank_length_m: 0.402396
foot_inertia_kg_m2: 0.00712742
shank_inertia_kg_m2: 0.0440564
foot_cm_along_m: 0.0675074
foot_cm_normal_m: -0.00388746
shank_cm_along_m: 0.227681
shank_cm_normal_m: 0.0
