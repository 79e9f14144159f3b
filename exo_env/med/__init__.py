"""MedSwing-v0: the swing of a prosthetic leg actuated by a momentum exchange device (MED).

The plant is a compass-gait biped (CGB) whose human joint torques are modelled by virtual
gravity (Kreuk 2021, after Asano et al.); the MED (a scissor pair of control-moment gyroscopes)
puts a free moment on the swing leg. Angles follow the thesis's CGB convention (from the
vertical, clockwise positive, θ1 stance leg, θ2 swing leg), not the project's gait frame;
:mod:`exo_env.med.state_map` converts between the two. See ``docs/MODEL-MED.md``.
"""
