# TD3 hyperparameters in RL Baselines3 Zoo's format, keyed by environment id; see sac.yml
# (the same horizon, the same caveat: not tuned here). Exploration is Gaussian action noise of
# noise_std in action units.
BentKneeWalkerContinuous-v0:
  n_envs: 8
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 1e-3
  buffer_size: 300000
  learning_starts: 2000
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
# From scratch (issue 20's algorithms table): one env (an env step is a whole walking step),
# a gradient step a walking step, the same noise as the continuous entry. Not tuned.
BentKneeWalker-v0:
  n_envs: 1
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 1e-3
  buffer_size: 50000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.05
  policy_kwargs: "dict(net_arch=[256, 256])"
