# Foot and shank parameters of the subject of gait 'sm2019_2014029_c5' (89.9 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.87372
shank_mass_kg: 4.43432
foot_length_m: 0.150519
shank_length_m: 0.419567
foot_inertia_kg_m2: 0.0124083
shank_inertia_kg_m2: 0.058188
foot_cm_along_m: 0.0808123
foot_cm_normal_m: -0.00465364
shank_cm_along_m: 0.237397
shank_cm_normal_m: 0.0
