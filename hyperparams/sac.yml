# SAC hyperparameters in RL Baselines3 Zoo's format, keyed by environment id; see ppo.yml.
#   python train.py --algo sac --env-id BentKneeWalkerContinuous-v0
#   python -m rl_zoo3.train --algo sac --env BentKneeWalkerContinuous-v0 \
#       --gym-packages bentknee_gym --conf-file hyperparams/sac.yml

# One env step is 10 ms of simulated time, a walking step some 60 env steps: a longer horizon
# than v0's. These values are a plain SAC for a low-dimensional continuous task with the
# exploration started small (the walker falls from large action noise); they are not tuned
# here, and no result of this project rests on them.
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
