"""Configuration shared by the environments: validation of pairs and choices (numbers are
checked by :func:`bentknee_gym.params.number`), action maps, the gait cache."""

from __future__ import annotations

import math
import warnings
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ..gait import find_gait, initial_guess
from ..params import WalkerParams, number

_FIELDS = frozenset(WalkerParams.field_names())
_KERNEL_FLOATS = (np.dtype(np.float32), np.dtype(np.float64))


def as_action(action) -> np.ndarray:
    """An action array the numba kernels take: native float32/float64 pass as they are (the
    fast path); every other real dtype (ints, bools, float16, big-endian, longdouble) is
    converted to float64; complex values are refused."""
    if type(action) is np.ndarray and action.dtype in _KERNEL_FLOATS:
        return action
    a = np.asarray(action)
    if a.dtype.kind == "c":
        raise ValueError(f"action must be real numbers, got dtype {a.dtype}")
    if a.dtype.kind == "O":  # None would become NaN and be refused as one, misleadingly
        raise ValueError(f"action must be numbers, got an object array {action!r}")
    try:
        return np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"action must be numbers, got {action!r}") from None


def walker_params(params: Optional[WalkerParams], overrides: Mapping[str, Any]) -> WalkerParams:
    """The walker of an environment: ``params`` (default: the paper's), with the keyword
    arguments named after WalkerParams fields applied on top (validated by WalkerParams)."""
    unknown = sorted(set(overrides) - _FIELDS)
    if unknown:
        raise TypeError(f"unknown argument(s) {', '.join(unknown)}: neither an environment "
                        f"argument nor a WalkerParams field ({', '.join(sorted(_FIELDS))})")
    if params is not None and not isinstance(params, WalkerParams):
        raise ValueError(f"params must be a WalkerParams or None, got {params!r}")
    base = WalkerParams() if params is None else params
    return base.replace(**overrides) if overrides else base


def value_range(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf,
                unit: str = "") -> tuple[float, float]:
    """A (low, high) pair with lo <= low < high <= hi, or a ValueError naming the argument."""
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    a = number(f"{name}[0]", a, lo, hi, unit=unit)
    b = number(f"{name}[1]", b, lo, hi, unit=unit)
    if not a < b:
        raise ValueError(f"{name} must have low < high, got {value!r}")
    return a, b


def choice(name: str, value: Any, options: Sequence[Any]) -> Any:
    if value not in options:
        raise ValueError(f"{name} must be one of {tuple(options)}, got {value!r}")
    return value


class ActionMap:
    """Linear maps of the action [-1, 1]^n onto physical ranges (one (low, high) per entry),
    each with an optional anchor: a physical value (the paper's controller) that one float32
    action maps to exactly.

    The map is value = low + (a + 1) / 2 * (high - low) in float64, clipped to [low, high]
    (a = -1 gives low exactly, a = 0 the midpoint when that is a float). A float32 action
    resolves a range to about 6e-8 of its width, so a value such as alpha = 8 deg in (0, 20)
    has no exact preimage; the anchor action (the float32 nearest to the value's preimage)
    then maps to the anchor value itself, a correction below that resolution.
    """

    def __init__(self, ranges: Sequence[tuple[float, float]],
                 anchors: Optional[Sequence[Optional[float]]] = None):
        n = len(ranges)
        anchors = [None] * n if anchors is None else list(anchors)
        # Rows: low, high, anchor action (NaN: none), anchor value. What the kernels take.
        self.table = np.full((4, n), np.nan)
        self.table[0] = [r[0] for r in ranges]
        self.table[1] = [r[1] for r in ranges]
        for i, v in enumerate(anchors):
            if v is not None and self.table[0, i] <= v <= self.table[1, i]:
                self.table[2, i] = float(self._preimage(i, float(v)))
                self.table[3, i] = v
        self.lo, self.hi = self.table[0], self.table[1]

    def __call__(self, a) -> np.ndarray:
        # float64 before any arithmetic: float32 sums would round differently from the kernels.
        a = np.asarray(a, dtype=np.float64)
        out = np.minimum(self.hi, self.lo + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5
                         * (self.hi - self.lo))
        hit = a == self.table[2]
        return np.where(hit, self.table[3], out)

    def anchor_action(self, i: int) -> Optional[np.float32]:
        """The float32 action that maps to entry i's anchor value, or None."""
        a = self.table[2, i]
        return None if math.isnan(a) else np.float32(a)

    def inverse(self, values: Sequence[float]) -> np.ndarray:
        """Float32 actions mapping onto values: exactly for the anchors, else to within the
        float32 resolution."""
        out = np.empty(len(values), dtype=np.float32)
        for i, v in enumerate(values):
            if self.table[3, i] == v:
                out[i] = np.float32(self.table[2, i])
            else:
                out[i] = self._preimage(i, float(v))
        return out

    def _linear(self, i: int, a: float) -> float:
        lo, hi = self.table[0, i], self.table[1, i]
        return min(hi, lo + (min(1.0, max(-1.0, a)) + 1.0) * 0.5 * (hi - lo))

    def _preimage(self, i: int, v: float) -> np.float32:
        """The float32 a whose linear image is nearest v, preferring an exact one."""
        lo, hi = self.table[0, i], self.table[1, i]
        a = np.float32(min(1.0, max(-1.0, 2.0 * (v - lo) / (hi - lo) - 1.0)))
        best, best_err = a, abs(self._linear(i, float(a)) - v)
        down = up = a
        for _ in range(16):
            if best_err == 0.0:
                break
            down = np.nextafter(down, np.float32(-1.0))
            up = np.nextafter(up, np.float32(1.0))
            for c in (down, up):
                err = abs(self._linear(i, float(c)) - v)
                if err < best_err:
                    best, best_err = c, err
        return best


# Gaits found so far in this process, keyed by the walker (WalkerParams is frozen, hashable).
_GAITS: dict = {}


def gait_state(params: WalkerParams) -> tuple[np.ndarray, bool]:
    """The walker's period-1 gait (post-impact state) from find_gait, computed once per
    configuration and process; if there is none, the initial guess (with a warning)."""
    hit = _GAITS.get(params)
    if hit is None:
        g = find_gait(params)
        if g.found:
            hit = (np.array(g.state, dtype=np.float64), True)
        else:
            warnings.warn(f"no gait found for this walker ({g.message}); episodes start from "
                          f"gait.initial_guess instead", RuntimeWarning, stacklevel=3)
            hit = (np.asarray(initial_guess(params), dtype=np.float64), False)
        _GAITS[params] = hit
    return hit[0].copy(), hit[1]
