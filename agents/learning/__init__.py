"""The learning layer: priors, clones, the training run, seeds, export.

train.py is the command and reads top to bottom; the work it names is here, one job a module:

- :mod:`agents.learning.options`: the command line generated from train.py's ``Options``,
  --config files, the options' validation, and options back to flags.
- :mod:`agents.learning.hyperparams`: RL Baselines3 Zoo's hyperparameter files, the callbacks
  and env wrappers they name, schedules, and the hyperparameters' validation.
- :mod:`agents.learning.run_folder`: the run folder: config.json, state.json, its lock,
  checkpoints, and finding the checkpoint a resume starts from.
- :mod:`agents.learning.experiment`: the envs, the model, the callbacks, the training loop
  with its clean stop on Ctrl-C, the evaluations and the end-of-run benchmark.
- :mod:`agents.learning.seed_runner`: ``--seeds``: one train.py process per seed, locally or
  on Ray, and their summary.

These modules never import train.py: it imports them.
"""
