# PPO hyperparameters in RL Baselines3 Zoo's format, keyed by environment id. train.py reads
# this file (its --timesteps and --n-envs default to n_timesteps and n_envs), and so does the Zoo:
#   python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \
#       --conf-file hyperparams/ppo.yml
# policy_kwargs is a dict(...) of literals: the Zoo eval()s it, train.py parses it without eval.

# BentKneeWalker-v0: README's main command (`train.py` with no flags), the fast and robust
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
    - agents.learning.clones.CloneFeedback: {rounds: 8, episodes: 40, epochs: 200, value_steps: 4096}
  env_wrapper:
    - agents.learning.priors.GaitStarts: {fraction: 0.5, gaits: [feedback]}
    - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
    - agents.learning.priors.DisturbanceMix: {push_rate: 1.0, push_impulse: 0.4, ground_height: 0.005, mass_fraction: 0.1}

# One env step is 10 ms (a walking step some 50 of them, an episode 2000): the policy decides
# the hip gain and the ankle torque, and sees the time since heel strike. It starts as a
# behaviour clone of the best constant-k kick profile from the common start at the env's lock
# angle of 10 deg (agents/best_fixed_continuous.json from_start, 0.562 m/s), its value head
# fitted on that profile's returns and the VecNormalize statistics fitted on its steps and then
# frozen (agents.learning.clones.KickProfileClone). The walker falls from white action noise of std 0.03
# per 10 ms, and PPO then learns to walk slower under the noise; gSDE's noise, one draw per
# rollout, is a consistent change of the policy that the walk survives. Small updates
# (learning rate 3e-5, 16k steps each, 3 epochs, clip 0.1) keep the clone; gamma 0.99 (1 s);
# no curriculum; no energy term. docs/training.md has the runs this was chosen from. It gains
# little over its prior (0.562 -> 0.574 m/s in 900k steps); SAC without a prior (sac.yml)
# reaches 0.80 in 100k, and is the committed continuous policy's algorithm.
BentKneeWalkerContinuous-v0:
  n_envs: 8
  n_timesteps: !!float 5e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-5
  n_steps: 2048
  batch_size: 4096
  n_epochs: 3
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: -1
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-4.5, ortho_init=True)"
  callback:
    - agents.learning.clones.KickProfileClone: {profile: from_start, log_std: -4.5}
  env_wrapper:
    - agents.learning.priors.TrainingReward: {energy_cost_weight: 0}
