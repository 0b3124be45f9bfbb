"""Forests of continuation: which point of a line or a grid continues from which."""

from __future__ import annotations

from typing import Optional, Sequence, Union


def nearest(values: Sequence[float], target: float) -> int:
    return min(range(len(values)), key=lambda i: abs(values[i] - target))


def line_parents(n: int, root: Union[int, Sequence[int]]) -> list[Optional[int]]:
    """Chains running outwards along a line of n points from ``root``, or from each of several
    roots (each point continues from the side of its nearest root): more roots, more chains to
    run in parallel, at the price of one search without a guess per root."""
    roots = sorted({root} if isinstance(root, int) else set(root))
    if not roots or any(not 0 <= r < n for r in roots):
        raise ValueError(f"roots {root} outside 0..{n - 1}")
    parents: list[Optional[int]] = []
    for i in range(n):
        r = min(roots, key=lambda r: (abs(i - r), r))
        parents.append(None if i == r else (i - 1 if i > r else i + 1))
    return parents


def comb_parents(shape: tuple[int, int], root: tuple[int, int]) -> list[Optional[int]]:
    """A comb over a 2-D grid flattened in C order (index i * shape[1] + j): a spine along axis 0
    through ``root``, and from each spine point chains running both ways along axis 1."""
    n0, n1 = shape
    r0, r1 = root
    if not (0 <= r0 < n0 and 0 <= r1 < n1):
        raise ValueError(f"root {root} outside the grid {shape}")
    spine = line_parents(n0, r0)
    row = line_parents(n1, r1)
    parents: list[Optional[int]] = []
    for i in range(n0):
        for j in range(n1):
            if j == r1:
                parents.append(None if spine[i] is None else spine[i] * n1 + r1)
            else:
                parents.append(i * n1 + row[j])
    return parents
