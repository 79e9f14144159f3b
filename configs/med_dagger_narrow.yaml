# A variant of configs/med_dagger.yaml (not shipped): the network 64 x 64, 60 epochs, 6 rounds. On the
# validation walkers with fresh seeds 102-104 it landed 77 % of the reachable targets against the
# shipped policy's 92 % (configs/med_dagger.yaml, seed 1; 84 % with seed 0; python -m tools.med_dagger.compare). Train: python -m tools.med_dagger.train --config configs/med_dagger_narrow.yaml --out DIR
# Data: the toe-offs of the gait library's train walkers only (plant = model = Table II, the start
# state perturbed by the env's initial-state noise, z_ref uniform); the round is chosen on the
# validation walkers' toe-offs (seeds 100-...) by the rule below; no test walker, no evaluation seed.

seed: 0
torch_threads: 1
expert: nmpc-event-landing
z_ref_range: [0.5, 1.3]     # m, uniform per episode (the sweep's span)
round0:
  episodes: 240             # the expert in control, DART: with probability p a step's torque is perturbed
  perturb_probability: 0.2
  perturb_std_nm: 1.0
dagger:
  rounds: 6
  episodes: 160             # the learner in control, the expert labelling every step
policy:
  net_arch: [64, 64]        # tanh hidden layers; the output a in [-1, 1] maps onto [0, 5] N·m
training:
  epochs: 60
  batch_size: 256
  learning_rate: 0.002
validation:
  walkers: validation
  seeds: [100, 101]          # start-state draws per walker and target
  z_ref: [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3]
