# Foot and shank parameters of the subject of gait 'sm2019_2014029_c4' (89.9 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.87372
shank_mass_kg: 4.43432
foot_length_m: 0.150411
shank_length_m: 0.420102
foot_inertia_kg_m2: 0.0123905
shank_inertia_kg_m2: 0.0583366
foot_cm_along_m: 0.0807542
foot_cm_normal_m: -0.00465029
shank_cm_along_m: 0.2377
shank_cm_normal_m: 0.0
