# PPO from a clone of the two-step lookahead (agents.controllers.step_lookahead), in RL
# Baselines3 Zoo's format; see ppo.yml, whose BentKneeWalker-v0 entry this is but for the
# teacher. The clone copies a controller designed from the model (the lookahead on the
# nominal walker's step map, 1.166 m/s and 0.93 / 1.00 / 1.00 under the three headline
# disturbances), by DAgger with the three headline disturbances in every other pair of episodes, so that
# its data hold the lookahead's recoveries; then PPO under one disturbance at a time as in
# ppo.yml. A pilot, not a committed recipe: on two seeds worse than ppo.yml under every
# disturbance (docs/studies/2026-12-22-step-lookahead.md).
#   python train.py --hyperparams-file hyperparams/ppo_lookahead.yml
BentKneeWalker-v0: README's main command (`train.py` with no flags), the fast and robust
# recipe (agents/policies/ppo_walker_v0_fast_robust.md; the search it was chosen by:
# docs/studies/2026-12-21-fast-and-robust.md). One env step is a whole walking step, an
# episode some 40 of them.
#
# The policy starts as a copy of a controller designed from the model, not found by RL:
# agents.learning.clones.CloneFeedback behaviour-clones agents.controllers.gait_chain_lqr's LQR
# along a chain of gaits (1.267 m/s from the common start, fragile: it falls under every
# disturbance) by DAgger, 8 rounds of 40 episodes, 200 epochs; then fits the critic on 4096
# steps of the clone's own rollouts (value_steps), so that PPO's first updates judge the
# clone's actions by a critic of the clone and not a random one. PPO then learns robustness
# under the env's own disturbances, one at a time per episode as the benchmark measures them
# (agents.learning.priors.DisturbanceMix: none, pushes of up to 0.4 N s once a second, ground
# of +-5 mm, or masses +-10%; the evaluation env mixes them too, so the best model kept walks
# best under them). learning rate 3e-4, clip 0.1, 10 epochs, exploration std 0.03
# (log_std_init -3.5): the cautious fine-tuning of ppo_feedback.yml never learns robustness.
# Half the training episodes start on the chain's top gait. No energy term.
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
