# PPO from a clone of the two-step lookahead (agents.controllers.step_lookahead), in RL
# Baselines3 Zoo's format; see ppo.yml, whose BentKneeWalker-v0 entry this is but for the
# teacher. The clone copies a controller designed from the model (the lookahead on the nominal
# walker's step map, 1.166 m/s and 0.93 / 1.00 / 1.00 under the three headline disturbances), by
# DAgger with the three headline disturbances in every other pair of episodes, so that its data
# hold the lookahead's recoveries; then PPO under one disturbance at a time as in ppo.yml. A
# pilot, not a committed recipe: on two seeds worse than ppo.yml under every disturbance
# (docs/studies/2026-12-22-step-lookahead.md).
#   python train.py --hyperparams-file hyperparams/ppo_lookahead.yml
BentKneeWalker-v0:
  n_envs: 8
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  n_steps: 64
  batch_size: 128
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-3.5, ortho_init=True)"
  callback:
    - agents.learning.clones.CloneFeedback: {teacher: lookahead, rounds: 8, episodes: 40, epochs: 200, value_steps: 4096, disturbances: {push_rate: 1.0, push_impulse: 0.4, ground_height: 0.005, mass_fraction: 0.1}}
  env_wrapper:
    - agents.learning.priors.GaitStarts: {fraction: 0.5, gaits: [feedback]}
    - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
    - agents.learning.priors.DisturbanceMix: {push_rate: 1.0, push_impulse: 0.4, ground_height: 0.005, mass_fraction: 0.1}
