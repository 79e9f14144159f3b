seed: 0
torch_threads: 1
expert: mpc-long
expert_params:
  w_energy: 0.5
env:
  preview_steps: 10
  preview_torque: true
walkers: train
walker_names: []
scenarios:
  nominal: 2
  no-torque-sensor: 1
  large-noise: 2
  realistic-sensors: 2
  model-mismatch: 1
env_seed_base: 0
round0:
  episodes: 576
  perturb_probability: 0.15
  perturb_span: 2
dagger:
  rounds: 8
  episodes: 384
policy:
  net_arch:
  - 256
  - 256
  memory_lags:
  - 1
  - 2
  - 3
  - 4
  - 6
  - 8
  - 12
  - 16
  filter_time_constants:
  - 3.0
  - 10.0
  - 30.0
  actuator_signal: false
  expert_state: false
  nominal_estimate: true
training:
  epochs: 12
  batch_size: 512
  learning_rate: 0.001
  switch_penalty: 1.0
estimator:
  hidden: 0
  epochs: 100
  learning_rate: 0.003
  batch_episodes: 32
validation:
  walkers: validation
  walker_names: []
  scenarios:
  - nominal
  - no-torque-sensor
  - large-noise
  - model-mismatch
  - realistic-sensors
  seeds:
  - 100
  - 101
  - 102
  hysteresis:
  - 0.0
  - 0.5
  - 1.0
  - 2.0
  tie_tolerance: 0.01
  switch_penalty: 0.02
  switch_allowance: 2.0
  energy_penalty: 0.02
  energy_allowance: 2.0
