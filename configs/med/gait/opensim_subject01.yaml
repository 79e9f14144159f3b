# Gait-driven swing leg (MedSwing-v0, plant="gait") for the opensim_subject01 gait.
# Joint impedance around the recorded trajectory, tau_fb = -kappa [K_h e_h + D_h de_h] - kappa [K_k e_k + D_k de_k]:
# the nominal gains below fix the form and the hip:knee ratios (an assumption, docs/MODEL-MED.md §7);
# only the scale kappa is calibrated, so that 5 N·m of MED torque on the shank over the full swing
# scales the heel-strike step length z_hs by the NMS model's 0.7903/0.5882 = 1.3436 (Kreuk 2021, closed-loop results).
# kappa is recomputed (and this file rewritten) by: python -m exo_env.med.gait_plant opensim_subject01
osim: opensim-gait10dof18musc/subject01.osim
hip_stiffness_nm_rad: 1.0
hip_damping_nms_rad: 0.1
knee_stiffness_nm_rad: 1.0
knee_damping_nms_rad: 0.1
# calibration: target unattainable (opensim_subject01: no impedance scale reaches the ratio 1.3436; the largest is 1.0654 at kappa = 238.6 (landing-window edge)); kappa = 1.25 x landing-edge kappa 238.585
kappa: 298.231
calibration_ratio: 1.056427  # z_hs(5 N·m on the shank)/z_hs(0) with this kappa
