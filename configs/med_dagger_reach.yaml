# med-dagger (agents/med_policy.py, MedDaggerController): the imitation of nmpc-event-landing on
# MedSwing-v0 by DAgger. Variant: each training target drawn within what its start reaches (its
# landings under u ≡ 0 and u ≡ 5 N·m, within z_ref_range), so that a start with a narrow reach is
# trained on the targets it can land on rather than mostly on ones it cannot.
# Train: python -m tools.med_dagger.train --config configs/med_dagger_reach.yaml --out DIR
# Data: the toe-offs of the gait library's train walkers only (plant = model = Table II, the start
# state perturbed by the env's initial-state noise, z_ref uniform); the round is chosen on the
# validation walkers' toe-offs (seeds 100-101) by the rule of tools/med_dagger/train.py; against the
# shipped policy on seeds no choice has used. No test walker, no evaluation seed.

seed: 1
torch_threads: 1
expert: nmpc-event-landing
z_ref_range: [0.5, 1.3]     # m, uniform per episode (the sweep's span)
z_ref_within_reach: true    # ... over the part of the span the episode's start reaches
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
