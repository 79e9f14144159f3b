# The dagger controller (agents/dagger.py): imitation of mpc-long with memory, by DAgger.
# Variant: the shipped recipe (configs/dagger_energy.yaml) with the switch term weighted 1 + 4 on
# the samples whose previous level was taken one period before: the shipped policy's excess
# switches over its expert's are returns to the level before within one or two periods.
# Train:  python -m tools.dagger.train --config configs/dagger_fresh.yaml --out DIR   (tools/dagger/train.py)
# Data come from the gait library's train walkers only; the round and the hysteresis are chosen
# on the validation walkers (tools/dagger/validate.py states the rule); no test walker and no
# evaluation seed (1000-1019) is used.

seed: 0                  # network initialisation, minibatch order, DART draws
torch_threads: 1
expert: mpc-long         # built and reset per episode as the harness builds it
expert_params:           # the labelling expert; the validation rule's reference is this expert too
  w_energy: 0.5
env:                     # the policy's observation: 10 periods of reference preview with the torque preview
  preview_steps: 10
  preview_torque: true
walkers: train
# training environments per train walker and scenario (the harness's scenarios, one gait cycle
# per episode): the policy is shipped for every scenario of the leaderboard, nominal counted twice
scenarios:
  nominal: 2
  no-torque-sensor: 1
  large-noise: 2
  realistic-sensors: 2
  model-mismatch: 1
env_seed_base: 0         # environment seeds 0 … (rounds × environments − 1), each environment reseeded per round

round0:                  # the expert in control with DART perturbations
  episodes: 576          # 6 per environment
  perturb_probability: 0.15
  perturb_span: 2        # force levels either side of the expert's
dagger:                  # then the learner in control (greedy), the expert labelling
  rounds: 8
  episodes: 384          # 4 per environment and round

policy:
  net_arch: [256, 256]   # ReLU hidden layers
  memory_lags: [1, 2, 3, 4, 6, 8, 12, 16]   # control periods back of the signals' differences
  filter_time_constants: [3, 10, 30]       # the five signals' first-order low-passes [control periods]
  nominal_estimate: true   # the policy's own nominal-model estimate (ê, ê̇, d̂: exo_env.plant.nominal_estimator) appended

training:                # per round, on the whole aggregate, warm-started
  epochs: 12
  batch_size: 512
  learning_rate: 0.001   # Adam
  switch_penalty: 1.0    # λ: + λ × the probability off the previous applied level where the expert kept it
  switch_fresh_weight: 4.0   # β: that term weighted 1 + β where the previous level was taken one period before

validation:
  walkers: validation
  scenarios: [nominal, no-torque-sensor, large-noise, model-mismatch, realistic-sensors]
  seeds: [100, 101, 102]
  hysteresis: [0.0, 0.5, 1.0, 2.0]   # logits: the previous level kept unless another wins by more
  tie_tolerance: 0.01    # rule scores within 1 % of the best are tied; the fewest switches wins
  # the rule score: the score plus 0.02 per mean force switch beyond mpc-long's + 2 and 0.02 per
  # joule of E_in beyond mpc-long's + 2 J (means over the scenarios, on the same runs)
  switch_penalty: 0.02
  switch_allowance: 2.0
  energy_penalty: 0.02
  energy_allowance: 2.0
