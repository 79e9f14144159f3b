# Foot and shank parameters of the subject of gait 'sm2019_2014031_c5' (67.2 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.4006
shank_mass_kg: 3.31464
foot_length_m: 0.131319
shank_length_m: 0.389607
foot_inertia_kg_m2: 0.00705985
shank_inertia_kg_m2: 0.0375055
foot_cm_along_m: 0.0705041
foot_cm_normal_m: -0.00406003
shank_cm_along_m: 0.220446
shank_cm_normal_m: 0.0
