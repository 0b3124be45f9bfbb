# The committed policy's recipe (agents/policies/ppo_walker_v0), in RL Baselines3 Zoo's format:
#   python train.py --hyperparams-file hyperparams/ppo_feedback.yml
#   python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo_feedback.yml
# hyperparams/ppo.yml keeps the README main command's recipe (a constant-action prior).

# One env step is a whole walking step and an episode some 30-45 of them: a short horizon, so
# a plain PPO with small rollouts.
#
# The policy starts as a copy of a controller designed from the model, not found by RL:
# agents.controllers.gait_chain_lqr's LQR on the env's linearised step map along a chain of gaits from the
# paper's to a fast unstable one (1.304 m/s), climbed in three steps by its jumps
# (docs/benchmark.md; 1.267 m/s from the common start). agents.learning.clones.CloneFeedback
# behaviour-clones it into the policy's mean (DAgger, 10 rounds, 300 epochs, action noise
# 0.003; 8 rounds, 200 epochs and noise 0.005 cloned it some 0.005 m/s slower) before the
# first PPO update; half the training episodes then start on the chain's top gait (the other
# half, every evaluation and the benchmark at the common start). PPO only fine-tunes,
# cautiously and briefly: exploration noise of std 0.011 (log_std_init -4.5; noise of 0.05
# made it fall and learn a slower gait), clip_range 0.05, learning_rate 2e-5 and 2k steps,
# because in every setting tried PPO's fine-tuning walked the clone slower, never faster
# (five seeds of 10k steps at learning rate 1e-4: 1.256-1.260 m/s after one update,
# 1.18-1.21 at 10k; docs/training.md). train.py --eval-freq 512 evaluates after every
# update and keeps the best model by evaluation return. Five seeds of this file: 1.262-1.266
# m/s, interquartile mean 1.264 (agents/results/seeds/summary.md).
BentKneeWalker-v0:
  n_envs: 8
  n_timesteps: 2048
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 2e-5
  n_steps: 64
  batch_size: 128
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.05
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-4.5, ortho_init=True)"
  callback:
    - agents.learning.clones.CloneFeedback: {rounds: 10, episodes: 40, epochs: 300, action_noise: 0.003}
  env_wrapper:
    - agents.learning.priors.GaitStarts: {fraction: 0.5, gaits: [feedback]}
    - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
