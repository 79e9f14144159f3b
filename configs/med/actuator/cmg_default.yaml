# Scissor pair of control-moment gyroscopes (Kreuk 2021, Appendix A, Eqs. 13-19).
# ASSUMPTIONS: the thesis gives no CMG numbers (docs/MODEL-MED.md §6, §9 item 18). These are chosen so that
# H_max = 2 I_Ws Omega = 2.5 N·m·s covers 5 N·m over a whole 0.45 s swing (2.25 N·m·s) from gamma0 = 0.
# The action is the gimbal rate; torque = 2 I_Ws Omega cos(gamma) gamma_rate (Eq. 14).
kind: cmg
torque_min_nm: 0.0
torque_max_nm: 5.0
flywheel_inertia_kg_m2: 0.0025   # I_Ws (assumed)
spin_rate_rad_s: 500.0           # Omega, about 4 800 rpm (assumed)
gimbal_rate_max_rad_s: 10.0      # |gamma_rate| limit (assumed)
gimbal_angle0_rad: 0.0           # gamma at swing start (assumed; every single swing starts here, tools/studies/med_strides.py returns it there during stance)
singular_cos: 0.05               # |cos gamma| < 0.05 is reported as singular
