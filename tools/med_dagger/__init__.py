"""The training of ``med-dagger``, the imitation of a landing-aware MPC on MedSwing-v0 (tooling:
it uses the baselines as the expert; the controller it ships decides with numpy alone)."""
