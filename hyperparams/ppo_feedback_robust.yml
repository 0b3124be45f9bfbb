# The robust policy's recipe (agents/policies/ppo_walker_v0_robust), in RL Baselines3 Zoo's format:
#   python train.py --hyperparams-file hyperparams/ppo_feedback_robust.yml
#   python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo_feedback_robust.yml
#
# hyperparams/ppo_feedback.yml's clone of agents.controllers.gait_chain_lqr's linear feedback (the same DAgger),
# then PPO under the env's own disturbances, all at once and at the benchmark's strengths:
# pushes of up to 0.4 N s once a second, ground of +-5 mm, masses +-10% (TrainingDisturbances;
# the evaluation env has them too, so the best model kept is the one that walks best under
# them). The fast recipe's cautious PPO (exploration std 0.011, learning rate 1e-4, clip 0.05,
# 5 epochs) does not learn robustness from the clone: 200k steps of it under these
# disturbances, evaluations at success 0.2-0.6. Larger steps and more noise do: learning rate
# 3e-4, clip 0.1, 10 epochs, log_std_init -3.5 (std 0.030); its evaluations (under the
# disturbances) rise from 0.70 m/s with success 0.5 at 20k steps to 1.12 with 1.00 at 180k,
# then drift slower (1.04-1.10 to 400k), so 200k. log_std_init -3.0 (std 0.050) peaked lower
# (1.09 at 120k) and fell to 0.87 at 400k. Seed 0, measured by the benchmark's 30 episodes
# per condition: nominally 1.150 m/s; success 1.00 under pushes of 0.4 N s, 5 mm ground and
# masses +-10%. Not every seed gets there: seeds 1 and 2's kept models walk 1.120 and 1.079
# m/s with success 0.90 under those pushes, seed 1's 0.93 at those masses (docs/training.md).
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
    - agents.learning.clones.CloneFeedback: {rounds: 8, episodes: 40, epochs: 200}
  env_wrapper:
    - agents.learning.priors.GaitStarts: {fraction: 0.5, gaits: [feedback]}
    - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
    - agents.learning.priors.TrainingDisturbances: {push_rate: 1.0, push_impulse: 0.4, ground_height: 0.005, mass_fraction: 0.1}
