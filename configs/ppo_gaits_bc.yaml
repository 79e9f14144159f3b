# PPO from demonstrations on the gait library's train split: the long-horizon MPC mpc-long
# demonstrates, a behaviour clone of it starts PPO, and PPO fine-tunes the clone. Environment,
# walkers and randomisation as configs/ppo_gaits.yaml (every episode one train walker, drawn
# uniformly, with its own leg and contact model; noise level, torque sensor, cadence, mass and
# friction spread, random phase). Read by agents.ppo.train (stages: agents/bc.py).
#
# Train:   exo train ppo --config configs/ppo_gaits_bc.yaml --out DIR
#          (DIR/bc_only: the clone before fine-tuning, a policy directory of its own)
# Compare: exo compare --gaits train --seeds 3 --jobs 1 --controllers ppo-gaits mpc-long \
#            --param ppo-gaits@bc.policy_dir=DIR/bc_only --param ppo-gaits@bcppo.policy_dir=DIR

seed: 0
n_envs: 16
n_threads: 1
torch_threads: 1
action_space: force-levels   # the expert's valve commands are cloned as force-level indices
total_timesteps: 1500000     # PPO steps after cloning (the first value_pretrain_steps with the actor frozen)
checkpoint_every: 250000

env:
  gait: opensim_subject01
  noise: small
  grf: model
  n_cycles: 1
  preview_steps: 5
  # reward consistent with what is imitated: mpc-long's own weights (W1 = 1.5 per deg², W2 = 3
  # per (rad/s)², W3 = 9.5 per J of switching loss, no supply-energy weight W4) scaled by 10/1.5
  # so that W1 stays 10. The shipped ppo-gaits weights (10, 1, 30, 10) charge the supply energy,
  # which mpc-long does not charge at all (it charges only the fill energy of a switch up, which
  # the reward cannot express), and weight the rate error 20 times less: fine-tuning under them
  # would first move the clone away from the expert.
  reward_weights: [10.0, 20.0, 63.3, 0.0]
  randomize:
    gaits:
      - opensim_subject01
      - opensim_subject01_left
      - sm2019_2014001_c1
      - sm2019_2014001_c1_left
      - sm2019_2014001_c4
      - sm2019_2014001_c5
      - sm2019_2014007_c4
      - sm2019_2014007_c5
      - sm2019_2014022_c4
      - sm2019_2014022_c5
      - sm2019_2014029_c4
      - sm2019_2014029_c5
    noise_level: [0.0, 1.0]
    torque_sensor_probability: 0.5
    cadence: [0.87, 1.15]
    mass_spread: 0.1
    friction_spread: 0.3
    random_phase: true

demonstrations:
  expert: mpc-long           # built per episode from the episode's EnvDescription, as the harness does
  expert_params: {}          # its shipped defaults (NH = 10, W = 1.5, 3, 9.5, W_fill = 5)
  n_envs: 16
  steps_per_env: 8000        # 128 000 expert-controlled samples
  perturb_probability: 0.1   # DART: one step in ten executes another level (the label stays the expert's)
  perturb_span: 2            # ... within two force levels of the expert's
  dagger_iterations: 2       # then twice: the clone in control (sampling), the expert labelling
  dagger_steps_per_env: 4000 # 64 000 samples per round
  seed_offset: 1000          # demonstration episodes do not repeat PPO's

bc:
  epochs: 30
  batch_size: 1024
  learning_rate: 0.001
  validation_fraction: 0.1
  value_pretrain_steps: 131072   # 8 PPO iterations fit the value network with the actor frozen

normalize:
  clip_obs: 10.0
  clip_reward: 10.0

ppo:
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0001      # a third of the from-scratch rate: fine-tuning, not relearning
  clip_range: 0.1            # smaller steps away from the clone
  ent_coef: 0.0              # no entropy bonus: it would flatten the clone's distribution
  net_arch: [64, 64]
