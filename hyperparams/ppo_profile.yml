# A PPO policy of the continuous env cloned from a controller designed from the model, in RL
# Baselines3 Zoo's format:
#   python train.py --hyperparams-file hyperparams/ppo_profile.yml --env-id \
#       BentKneeWalkerContinuous-v0 --eval-freq 2048
#   python -m agents.learning.export runs/RUN ppo_walker_continuous
#
# agents.learning.clones.CloneProfileFeedback behaviour-clones agents.controllers.profile_lqr's controller (LQR
# on a within-step profile of k and ankle torque along a chain of gaits from the paper's to
# 1.13 m/s, the lock angle at the env's 10 deg; docs/training.md) into the policy's mean
# (DAgger: 6 rounds of 16 episodes of 8 s, half at the common start, half on the chain's top;
# the controller remembers its step's profile, so the labels are taken along each episode) before
# the first PPO update. PPO then only fine-tunes, cautiously (small noise, clip range and
# learning rate, as hyperparams/ppo_feedback.yml for v0), every episode from the common start,
# for 8192 steps; train.py --eval-freq keeps the best evaluated model. The committed
# agents/policies/ppo_walker_continuous is this entry, seed 0 (120 s of wall clock, the clone
# most of it): train.py's evaluations 1.102, 1.105, 1.109, 1.111 m/s at 2k-8k steps, no falls
# (the clone walks as fast as its controller; PPO's 8k steps move it little). The policy's net
# is 256x256 (the controller's profile jumps at its 50 ms knots, which the mean must follow),
# the value net 64x64 (the zip stays under 1 MB).
BentKneeWalkerContinuous-v0:
  n_envs: 8
  n_timesteps: 8192
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 1e-4
  n_steps: 256
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.05
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch={'pi': [256, 256], 'vf': [64, 64]}, log_std_init=-4.5, ortho_init=True)"
  callback:
    - agents.learning.clones.CloneProfileFeedback: {rounds: 6, episodes: 16, verbose: 1}
