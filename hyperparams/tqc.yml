# TQC (sb3-contrib) hyperparameters in RL Baselines3 Zoo's format, keyed by environment id.
#   python train.py --algo tqc --env-id BentKneeWalkerContinuous-v0
#   python -m rl_zoo3.train --algo tqc --env BentKneeWalkerContinuous-v0 \
#       --gym-packages bentknee_gym --conf-file hyperparams/tqc.yml
#
# From scratch (issue 20's algorithms table): no prior, no clone, no starts on model gaits, the
# env's own reward and start. The values are the Zoo's TQC defaults for its MuJoCo tasks
# (256x256 critics, 2 quantile critics of 25 quantiles, 2 dropped per net, ent_coef auto) with
# the exploration started small (log std -2: the walker falls from large action noise, as
# sac.yml says) and a replay buffer of the budget's size. Not tuned; no result rests on them yet.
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
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-2.0, n_critics=2, n_quantiles=25)"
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
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-2.0, n_critics=2, n_quantiles=25)"
