seed: 1
torch_threads: 1
expert: nmpc-event-landing
z_ref_range:
- 0.5
- 1.3
z_ref_within_reach: true
round0:
  episodes: 240
  perturb_probability: 0.2
  perturb_std_nm: 1.0
dagger:
  rounds: 8
  episodes: 160
policy:
  net_arch:
  - 128
  - 128
training:
  epochs: 100
  batch_size: 256
  learning_rate: 0.002
validation:
  walkers: validation
  seeds:
  - 100
  - 101
  z_ref:
  - 0.5
  - 0.6
  - 0.7
  - 0.8
  - 0.9
  - 1.0
  - 1.1
  - 1.2
  - 1.3
