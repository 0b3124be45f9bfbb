"""Statistics of episodes and of seeds: what every table of the project reports.

- Per condition (:func:`summarise`): mean speed with a 95% Student-t interval, the success
  rate with a 95% Wilson interval, the energy figures as totals over the episodes.
- Over seeds (:func:`iqm`, :func:`bootstrap_interval`): the interquartile mean and its
  percentile bootstrap interval (Agarwal et al. 2021, "Deep RL at the edge of the statistical
  precipice"), computed with scipy.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

CONFIDENCE = 0.95


N_RESAMPLES = 9999


BOOTSTRAP_SEED = 0


def t_interval(x: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the Student-t confidence interval of the mean."""
    from scipy import stats

    a = np.asarray(x, dtype=np.float64)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return math.nan, math.nan, math.nan
    m = float(a.mean())
    if a.size == 1:
        return m, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + level / 2, a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))
    return m, m - half, m + half


def wilson_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    from scipy import stats

    if n == 0:
        return math.nan, math.nan
    z = float(stats.norm.ppf(0.5 + level / 2))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def summarise(episodes: list[dict]) -> dict:
    n = len(episodes)
    m, lo, hi = t_interval([e["speed"] for e in episodes])
    ok = sum(1 for e in episodes if not e["fell"])
    s_lo, s_hi = wilson_interval(ok, n)
    mgd = sum(e["mg"] * e["distance"] for e in episodes if e["distance"] > 0)
    e_in = sum(e["input_energy"] for e in episodes if e["distance"] > 0)
    w_pos = sum(e["positive_work"] for e in episodes if e["distance"] > 0)
    lengths = [x for e in episodes for x in e["step_lengths"]]
    periods = [x for e in episodes for x in e["periods"]]
    # Speed while walking: distance / time of the episodes that did not fall.
    walk = [e["distance"] / e["sim_time"] for e in episodes if not e["fell"] and e["sim_time"] > 0]
    falls: dict[str, int] = {}
    for e in episodes:
        if e["fell"]:
            falls[str(e["fall"])] = falls.get(str(e["fall"]), 0) + 1
    return {
        "episodes": n, "speed_mean": m, "speed_ci95": [lo, hi],
        "success_rate": ok / n if n else math.nan, "success_ci95": [s_lo, s_hi],
        "specific_cost": e_in / mgd if mgd > 0 else math.nan,
        "cost_of_transport": w_pos / mgd if mgd > 0 else math.nan,
        "step_length": float(np.mean(lengths)) if lengths else math.nan,
        "period": float(np.mean(periods)) if periods else math.nan,
        "walk_speed": float(np.mean(walk)) if walk else math.nan,
        "distance_mean": float(np.mean([e["distance"] for e in episodes])) if n else math.nan,
        "return_mean": float(np.mean([e["return"] for e in episodes])) if n else math.nan,
        "falls": falls,
    }


def iqm(x: Sequence[float]) -> float:
    """Interquartile mean: trims 25% at each end (of 5 values, the lowest and highest)."""
    from scipy.stats import trim_mean

    return float(trim_mean(np.asarray(x, dtype=np.float64), 0.25))


def bootstrap_interval(x: Sequence[float], statistic=iqm) -> tuple[float, float]:
    """95% percentile bootstrap interval of statistic over the values (NaN for fewer than 2;
    one value repeated has the zero-width interval at it)."""
    from scipy.stats import bootstrap

    x = np.asarray(x, dtype=np.float64)
    if x.size < 2:
        return float("nan"), float("nan")
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    res = bootstrap((x,), lambda s, axis=-1: np.apply_along_axis(statistic, axis, s),
                    confidence_level=CONFIDENCE, n_resamples=N_RESAMPLES, method="percentile",
                    random_state=np.random.default_rng(BOOTSTRAP_SEED), vectorized=True)
    return float(res.confidence_interval.low), float(res.confidence_interval.high)
