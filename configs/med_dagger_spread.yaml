# med-dagger (agents/med_policy.py, MedDaggerController): the imitation of nmpc-event-landing on
# MedSwing-v0 by DAgger. Variant: the training starts spread about each toe-off by σ = 0.02 rad and
# 0.2 rad/s instead of the environment's 0.01 rad and 0.05 rad/s (the train walkers' toe-off states
# themselves differ by 0.03-0.05 rad and 0.3-0.5 rad/s), to fill the gaps between the walkers.
# Train: python -m tools.med_dagger.train --config configs/med_dagger_spread.yaml --out DIR
# Data: the toe-offs of the gait library's train walkers only (plant = model = Table II, the start
# state perturbed by the env's initial-state noise, z_ref uniform); the round is chosen on the
# validation walkers' toe-offs (seeds 100-101) by the rule of tools/med_dagger/train.py; against the
# shipped policy on seeds no choice has used. No test walker, no evaluation seed.

seed: 1
torch_threads: 1
expert: nmpc-event-landing
z_ref_range: [0.5, 1.3]     # m, uniform per episode (the sweep's span)
initial_state_std: [0.02, 0.2]   # σ_θ rad, σ_θ̇ rad/s of the training starts about each toe-off
round0:
  episodes: 240             # the expert in control, DART: with probability p a step's torque is perturbed
  perturb_probability: 0.2
  perturb_std_nm: 1.0
dagger:
  rounds: 8
  episodes: 160             # the learner in control, the expert labelling every step
policy:
  net_arch: [128, 128]       # tanh hidden layers; the output a in [-1, 1] maps onto [0, 5] N·m
training:
  epochs: 100
  batch_size: 256
  learning_rate: 0.002
validation:
  walkers: validation
  seeds: [100, 101]          # start-state draws per walker and target
  z_ref: [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3]
