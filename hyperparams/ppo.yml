# PPO hyperparameters in RL Baselines3 Zoo's format, keyed by environment id. train.py reads
# this file (its --timesteps and --n-envs default to n_timesteps and n_envs), and so does the Zoo:
#   python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo.yml
# policy_kwargs is a dict(...) of literals: the Zoo eval()s it, train.py parses it without eval.

# One env step is a whole walking step and an episode some 30-60 of them: a short horizon, so
# a plain PPO with small rollouts. The policy starts at the zero action (the paper's controller
# with the default ranges) with small exploration noise (log_std_init -2: std 0.14), because
# this walker falls from action noise of 0.05 within a few steps; the Zoo's defaults (std 1)
# make it fall at once. Small rollouts, many updates: the mean action has far to travel (a kick
# of several N m) and PPO moves it by a fraction of the exploration noise per update.
BentKneeWalker-v0:
  n_envs: 8
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 1e-3
  n_steps: 64
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0, ortho_init=True)"
