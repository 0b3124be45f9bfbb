# The constant-action prior's recipe (agents/policies/ppo_walker_v0_prior; until the fast and
# robust recipe replaced it, README's main command), in RL Baselines3 Zoo's format:
#   python train.py --hyperparams-file hyperparams/ppo_prior.yml
#   python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo_prior.yml
# policy_kwargs is a dict(...) of literals: the Zoo eval()s it, train.py parses it without eval.

# One env step is a whole walking step and an episode some 30-60 of them: a short horizon, so
# a plain PPO with small rollouts and small exploration noise (log_std_init -2: std 0.14),
# because this walker falls from action noise of 0.05 within a few steps; the Zoo's defaults
# (std 1) make it fall at once.
#
# The policy starts from the fixed-controller frontier (agents/best_fixed.json, a prior the
# policy did not find itself; docs/training.md): its action mean is own_gait's constant action
# (the fastest stable constant-action gait, 1.105 m/s), and half the training episodes start
# on own_gait's or the ceiling's gait (the other half, every evaluation and the benchmark at
# the common start). The untrained policy falls on the first step from the common start (that
# kick is too strong for the slow start gait); PPO learns in about 20k steps to ramp up from
# it and to hold the gait. The training reward has no energy term (energy_cost_weight 0): with
# the env's weight 1 the same recipe was at 0.97 m/s after 140k steps, with 0 at 1.06 (seed 0).
# Measured, seed 0: evaluation speed 0.92 at 20k steps, 1.01 at 60k, 1.06 at 150k, 1.11 at
# 200k; without the prior and the curriculum 0.73 m/s at 300k steps.
BentKneeWalker-v0:
  n_envs: 8
  n_timesteps: !!float 1.5e5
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
  callback:
    - agents.learning.priors.ActionMeanPrior: {gait: own_gait}
  env_wrapper:
    - agents.learning.priors.GaitStarts: {fraction: 0.5, gaits: [own_gait, ceiling]}
    - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
