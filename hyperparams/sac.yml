# SAC hyperparameters in RL Baselines3 Zoo's format, keyed by environment id; see ppo.yml.
#   python train.py --algo sac --env-id BentKneeWalkerContinuous-v0
#   python -m rl_zoo3.train --algo sac --env BentKneeWalkerContinuous-v0 \
#       --gym-packages bentknee_gym --conf-file hyperparams/sac.yml

# One env step is 10 ms of simulated time, a walking step some 50 env steps. A plain SAC for a
# low-dimensional continuous task with the exploration started small (log std -2; the walker
# falls from large action noise), no prior, the env's own reward (energy term included), every
# episode from the common start. The committed agents/policies/sac_walker_continuous is this
# file's entry, seed 0, the best of its evaluations (100k steps, 0.797 m/s); the same run's
# evaluations collapsed after it (120k: every episode falls), as did a 64x64 variant's (0.527
# at 40k, falls from 60k) and an energy-free one's (0.564 at 40k, falls from 60k): take the
# best model, not the last (docs/training.md).
BentKneeWalkerContinuous-v0:
  n_envs: 8
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 300000
  learning_starts: 2000
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-2.0)"
# From scratch (issue 20's algorithms table): as tqc.yml's v0 entry, without its quantiles.
# One env step is a whole walking step (an episode some 40): one env, a gradient step a walking
# step. Not tuned.
BentKneeWalker-v0:
  n_envs: 1
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 50000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-2.0)"
