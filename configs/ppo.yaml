# PPO training configuration for KneeExo-v0 (read by agents.ppo.train; unknown keys are rejected).
#
# Train:   python -c "from agents.ppo import train; train('configs/ppo.yaml', 'runs/ppo')"
# Resume:  the same call with resume=True continues from the latest checkpoint in the run directory.

seed: 0                      # seeds torch/numpy/random (set_random_seed), PPO and the environments
n_envs: 16                   # sub-environments of the compiled vectorised env (KneeExoVecEnv)
n_threads: null              # numba threads stepping them (null: as many as numba has, at most n_envs)
action_space: force-levels   # "multidiscrete": 4 rail indices; "force-levels": Discrete index of a
                             # force level sorted by steady-state force (ForceLevelActions' table)
total_timesteps: 3000000     # sub-environment steps in the whole run (a resumed run counts from its checkpoint)
checkpoint_every: 100000     # sub-environment steps between checkpoints (also written on Ctrl-C)

env:                         # KneeExoEnv arguments, shared by every sub-environment
  gait: opensim_subject01
  noise: small               # the base noise; replaced per episode by randomize.noise_level
  grf: model
  n_cycles: 1
  preview_steps: 2
  # training cost (W1 per deg², W2 per (rad/s)², W3 per J of switching loss, W4 per J of supply
  # energy): the evaluation reward is (10, 1, 0.75); W3 and W4 make the policy save energy
  reward_weights: [10.0, 1.0, 30.0, 10.0]
  randomize:                 # domain randomisation, sampled per sub-environment at every reset
    noise_level: [0.0, 1.0]            # fraction of the "large" sensor noise
    torque_sensor_probability: 0.5     # chance that an episode has a knee torque sensor
    cadence: [0.87, 1.15]              # cadence factor (1.15 = 15 % faster gait)
    mass_spread: 0.1                   # segment masses and inertias within ±10 %
    friction_spread: 0.3               # knee friction within ±30 %
    random_phase: true                 # start at a uniformly random gait phase

normalize:                   # VecNormalize (statistics are saved with the policy)
  clip_obs: 10.0             # normalised observations are clipped to ±clip_obs
  clip_reward: 10.0          # normalised rewards are clipped to ±clip_reward

ppo:                         # stable_baselines3.PPO hyper-parameters
  n_steps: 256               # steps per sub-environment per rollout (rollout = n_steps * n_envs)
  batch_size: 512            # minibatch size (should divide n_steps * n_envs)
  n_epochs: 10               # optimisation passes over each rollout
  gamma: 0.99                # discount factor (per 10 ms control period)
  gae_lambda: 0.95           # GAE bias/variance trade-off
  learning_rate: 0.0003      # Adam step size
  clip_range: 0.2            # PPO clipping of the probability ratio
  ent_coef: 0.01             # entropy bonus (keeps the valve choices exploring)
  net_arch: [64, 64]         # hidden layers of the policy and value networks (tanh)
