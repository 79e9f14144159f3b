# Foot and shank parameters of the subject of gait 'sm2019_2014007_c5' (65 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.35475
shank_mass_kg: 3.20613
foot_length_m: 0.120634
shank_length_m: 0.405073
foot_inertia_kg_m2: 0.00576262
shank_inertia_kg_m2: 0.0392148
foot_cm_along_m: 0.0647671
foot_cm_normal_m: -0.00372966
shank_cm_along_m: 0.229196
shank_cm_normal_m: 0.0
