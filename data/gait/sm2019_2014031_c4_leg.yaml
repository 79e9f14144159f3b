# Foot and shank parameters of the subject of gait 'sm2019_2014031_c4' (67.2 kg),
# scaled by exo gait import from the template leg opensim_subject01 (opensim_subject01.yaml, 72.6 kg):
# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;
# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.
foot_mass_kg: 1.4006
shank_mass_kg: 3.31464
foot_length_m: 0.130074
shank_length_m: 0.38921
foot_inertia_kg_m2: 0.00692659
shank_inertia_kg_m2: 0.0374291
foot_cm_along_m: 0.0698355
foot_cm_normal_m: -0.00402153
shank_cm_along_m: 0.220221
shank_cm_normal_m: 0.0
