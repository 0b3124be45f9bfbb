"""The learning layer: what starts, trains and keeps a Stable-Baselines3 policy.

What a policy starts from:

- :mod:`agents.learning.policy`: a trained policy loaded with its observation statistics, as a
  controller of the benchmark.
- :mod:`agents.learning.priors`: starts from the fixed-controller search (an action-mean prior,
  episode starts on gaits) and the training reward's and disturbances' wrappers.
- :mod:`agents.learning.clones`: behaviour clones (DAgger) of the controllers designed from
  the model, before any RL.

The training run behind train.py (the command, which reads top to bottom; the work it names is
here, one job a module):

- :mod:`agents.learning.options`: the command line generated from train.py's ``Options``,
  --config files, the options' validation, and options back to flags.
- :mod:`agents.learning.hyperparams`: RL Baselines3 Zoo's hyperparameter files, the callbacks
  and env wrappers they name, schedules, and the hyperparameters' validation.
- :mod:`agents.learning.run_folder`: the run folder: config.json, state.json, its lock,
  checkpoints, and finding the checkpoint a resume starts from.
- :mod:`agents.learning.experiment`: the envs, the model, the callbacks, the training loop
  with its clean stop on Ctrl-C, the evaluations and the end-of-run benchmark.
- :mod:`agents.learning.seed_runner`: ``--seeds``: one train.py process per seed, locally or
  on Ray, and their summary (:mod:`agents.learning.seeds`).
- :mod:`agents.learning.export`: a run's best model as a committed policy.

These modules never import train.py: it imports them.
"""
