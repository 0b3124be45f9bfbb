"""The learning layer: what starts, trains and keeps a Stable-Baselines3 policy.

- :mod:`agents.learning.policy`: a trained policy loaded with its observation statistics, as a
  controller of the benchmark.
- :mod:`agents.learning.priors`: starts from the fixed-controller search (an action-mean prior,
  episode starts on gaits) and the training reward's and disturbances' wrappers.
- :mod:`agents.learning.clones`: behaviour clones (DAgger) of the controllers designed from
  the model, before any RL.
- :mod:`agents.learning.seeds`: the summary of a multi-seed run.
- :mod:`agents.learning.export`: a run's best model as a committed policy.
"""
