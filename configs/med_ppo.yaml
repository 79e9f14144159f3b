# PPO on MedSwing-v0 (read by agents.med_rl; unknown keys are rejected).
#
# Train:  python -m agents.med_rl --config configs/med_ppo.yaml --out agents/policies/med-ppo
algorithm: ppo
seed: 0
total_timesteps: 60000       # environment steps (one environment); SAC gets the same budget

env:                         # MedSwingEnv arguments (CGB plant, torque actuator 0-5 N·m, 10 ms steps)
  cgb: kreuk2021_table2      # the nominal plant; params_probability draws others within Table I bounds

task:                        # per-episode randomisation and training reward (agents/med_task.py)
  z_ref_range: [0.45, 1.35]          # m, uniform
  start_phase_probability: 0.5       # else the recorded toe-off
  start_phase_range: [0.0, 0.4]      # fraction of the recorded swing
  initial_state_noise: true          # 0.01 rad, 0.05 rad/s
  params_probability: 0.5            # CGB parameters uniform in Table I bounds (total mass fixed)
  disturbance_probability: 0.25      # a 10 ms pulse at swing start
  disturbance_segments: [swing_leg, stance_leg, hip]
  disturbance_amplitude: 30.0        # N·m on a leg, N on the hip, uniform in ±30
  miss_scale_m: 0.05                 # terminal reward -|z_hs - z_ref| / 5 cm
  torque_cost: 0.001                 # per step at 5 N·m

curve:                       # learning curve: deterministic policy on held-out seeds of the same distribution
  every: 5000
  episodes: 40
  seed: 1000000

hyperparameters:             # stable_baselines3.PPO
  learning_rate: 0.0003
  n_steps: 2048              # steps per rollout (one environment)
  batch_size: 64
  n_epochs: 10
  gamma: 0.995               # per 10 ms step; a swing is 30-90 steps
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  net_arch: [64, 64]         # separate policy and value networks, tanh (SB3's PPO default)
