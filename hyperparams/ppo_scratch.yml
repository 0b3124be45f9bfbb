# PPO from scratch (issue 20's algorithms table), in RL Baselines3 Zoo's format, keyed by
# environment id:
#   python train.py --hyperparams-file hyperparams/ppo_scratch.yml --env-id ENV --seeds 0 1 2 3 4
#   python -m rl_zoo3.train --algo ppo --env ENV --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo_scratch.yml
#
# From scratch: no prior, no clone, no starts on model gaits, nothing from
# agents/best_fixed*.json; the env's own reward (energy term included) and start. (ppo.yml's
# entries start from clones of controllers designed from the model.) The values are the Zoo's
# usual PPO ones for small continuous tasks with the exploration started small (log std -2:
# the walker falls from large action noise) and rollouts of a few episodes (v0's are some 40
# steps, the continuous env's 2,000). Not tuned.
# v0's budget: 1M steps; at 200k its five seeds' evaluations were still climbing
# (0.69-0.86 m/s).
BentKneeWalker-v0:
  n_envs: 8
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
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
BentKneeWalkerContinuous-v0:
  n_envs: 8
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0, ortho_init=True)"
