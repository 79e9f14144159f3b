# Foot and shank parameters of the subject of gait 'sm2019_2014050_c5' (61.9 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.29014
shank_mass_kg: 3.05322
foot_length_m: 0.119073
shank_length_m: 0.372517
foot_inertia_kg_m2: 0.00534674
shank_inertia_kg_m2: 0.0315831
foot_cm_along_m: 0.0639293
foot_cm_normal_m: -0.00368142
shank_cm_along_m: 0.210776
shank_cm_normal_m: 0.0
