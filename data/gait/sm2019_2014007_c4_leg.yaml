# Foot and shank parameters of the subject of gait 'sm2019_2014007_c4' (65 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.35475
shank_mass_kg: 3.20613
foot_length_m: 0.119927
shank_length_m: 0.406931
foot_inertia_kg_m2: 0.00569526
shank_inertia_kg_m2: 0.0395754
foot_cm_along_m: 0.0643874
foot_cm_normal_m: -0.0037078
shank_cm_along_m: 0.230247
shank_cm_normal_m: 0.0
