# The committed policy's recipe (agents/policies/ppo_walker_v0), in RL Baselines3 Zoo's format:
#   python train.py --hyperparams-file hyperparams/ppo_feedback.yml
#   python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo_feedback.yml
# hyperparams/ppo.yml keeps the README main command's recipe (a constant-action prior).

# One env step is a whole walking step and an episode some 30-45 of them: a short horizon, so
# a plain PPO with small rollouts.
#
# The policy starts as a copy of a controller designed from the model, not found by RL:
# agents.feedback's LQR on the env's linearised step map along a chain of gaits from the
# paper's to a fast unstable one (1.27 m/s; docs/training.md). agents.prior.CloneFeedback
# behaviour-clones it into the policy's mean (DAgger, 8 rounds) before the first PPO update;
# half the training episodes then start on that fast gait (the other half, every evaluation and
# the benchmark at the common start). PPO only fine-tunes, and cautiously: exploration noise of
# std 0.011 (log_std_init -4.5; noise of 0.05 made it fall and learn a slower gait: 0.90 m/s
# after 10k steps), clip_range 0.05 and learning_rate 1e-4 (3e-4 with clip_range 0.2 walked
# the clone down to 0.96 m/s in 5k steps and to falls from 20k). Measured, seed 0: the
# clone walks 1.205 m/s from the common start; PPO's fine-tuning does not improve it (five
# seeds of 20k steps: every seed's evaluation speed falls, 1.19 at 5k to 1.14 at 20k): the
# budget is short, and train.py --eval-freq 2500 keeps the best evaluated model
# (docs/training.md).
BentKneeWalker-v0:
  n_envs: 8
  n_timesteps: !!float 1e4
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 1e-4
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
    - agents.prior.CloneFeedback: {rounds: 8, episodes: 40, epochs: 200}
  env_wrapper:
    - agents.prior.GaitStarts: {fraction: 0.5, gaits: [feedback]}
    - agents.prior.TrainingReward: {energy_cost_weight: 0}
