"""The measuring stick: episodes, conditions and their statistics. Imports no controller.

- :mod:`agents.evaluation.conditions`: the nominal condition and the disturbance families.
- :mod:`agents.evaluation.episodes`: one seeded episode of any policy, the per-condition envs.
- :mod:`agents.evaluation.statistics`: the summary of a condition's episodes, t and Wilson
  intervals, the interquartile mean and its bootstrap interval over seeds.
- :mod:`agents.evaluation.front`: the check of a policy against the front of stable
  constant-action gaits (speed against cost of transport).
"""

from .conditions import FAMILIES, HEADLINE, Condition, condition, conditions, headline, nominal
from .episodes import (DEFAULT_EPISODES, DEFAULT_SEED, action_trace, env_for, evaluate,
                       make_env, run_episode)
from .statistics import bootstrap_interval, iqm, summarise, t_interval, wilson_interval

__all__ = ["DEFAULT_EPISODES", "DEFAULT_SEED", "FAMILIES", "HEADLINE", "Condition", "action_trace",
           "condition", "headline",
           "bootstrap_interval", "conditions", "env_for", "evaluate", "iqm", "make_env",
           "nominal", "run_episode", "summarise", "t_interval", "wilson_interval"]
