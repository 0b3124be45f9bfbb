"""Agents for bentknee-gym: the fixed-gain baselines, the benchmark and committed policies.

- :mod:`agents.baseline`: the paper's controller (k = 8 N m/rad, alpha = 10 deg, no kick) and
  the best fixed controllers (constant actions from ``agents/best_fixed.json``), all with
  Stable-Baselines3's ``predict()`` interface.
- :mod:`agents.frontier`: ``python -m agents.frontier`` searches the gaits of constant actions
  and writes ``agents/best_fixed.json``.
- :mod:`agents.benchmark`: ``python -m agents.benchmark [--policy PATH ...]`` evaluates the
  baselines and policies on identical seeded episodes, nominal and disturbed.
- ``agents/policies/``: trained policies (SB3 zip + VecNormalize statistics + a JSON of how
  they were made).

The names below are imported lazily, so ``python -m agents.benchmark`` does not import its own
module twice.
"""

__all__ = ["FixedActionPolicy", "RandomPolicy", "SB3Policy", "best_fixed_baseline",
           "load_policy", "paper_baseline"]


def __getattr__(name):
    if name in __all__:
        from . import baseline

        return getattr(baseline, name)
    raise AttributeError(f"module 'agents' has no attribute {name!r}")
