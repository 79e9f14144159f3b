# Guide-groove transmission dz1/dpsi(psi) (docs/MODEL.md §3): a logistic step from r_lo (deep flexion)
# to r_hi (near extension). Chosen so that the embedded gait (psi ~ 108-186 deg) stays inside the
# 0.0896 m stroke and its peak knee torques fit inside the force range; see docs/MODEL.md.
ratio_low_m_rad: 0.04
ratio_high_m_rad: 0.09
transition_knee_angle_deg: 155.0
transition_width_deg: 3.0
mid_stroke_knee_angle_deg: 160.0
