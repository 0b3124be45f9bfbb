"""The paper's figures 4 to 8 and two maps it could not afford, as PNG plus the data as CSV.

One function per figure, each ``fig*(out_dir, *, quick=False, sweeper=None) -> {"png", "csv"}``;
:func:`make_all` runs them all on one shared :class:`~bentknee_gym.sweep.Sweeper` (a process pool
or a Ray cluster, and an on-disk cache under ``out_dir/.cache`` so an interrupted run resumes).

Every figure draws the paper's stated numbers (``PAPER`` below) as black stars or dashed lines
so that agreement and disagreement show, and tells gaits apart: filled circles are stable
period-1 gaits, hollow circles unstable ones, triangles the stable period-2 gait that a
flip-unstable period-1 gait hands over to (both of its steps where steps differ).

Every CSV row of a gait carries all WalkerParams fields, so any row can be recomputed with
``bentknee gait`` or :func:`~bentknee_gym.gait.find_gait`.

Choices the paper leaves open (Fig. 6 and 7): each link's centre of mass stays at its middle and
its inertia scales as a uniform rod's, I = 0.027 kg m^2 * (m / 2 kg) * (l / 0.4 m)^2. Table 1's
0.027 is itself 1.0125 m l^2 / 12 for m = 2 kg, l = 0.4 m (and its leg's 0.21 is 4 * 0.8^2 / 12 =
0.213), so the scaling keeps the rod model and reproduces Table 1 exactly at the equal split.

The package, one job a module: ``_common`` (the paper's numbers, the grids, the session of a
figure, saving and the CSVs), ``drawing`` (the walker drawn on axes), ``sticks`` (Fig. 4),
``gait_curves`` (Fig. 5), ``ratios`` (Fig. 6 and 7), ``feet`` (Fig. 8), ``maps`` (the (alpha, k)
map), ``basin`` (the basin of attraction) and ``all_figures`` (:data:`FIGURES`, :func:`make_all`).
Every public name is importable from ``bentknee_gym.figures`` itself.
"""

from __future__ import annotations

from .._extras import require

# Before any module of the package imports matplotlib: a missing one is a one-line message.
require("matplotlib", "figures", "bentknee figures")
from ._common import (BASE, CLASS_COLORS, FULL, GAIT_COLUMNS, PAPER, PAPER_FIG6,  # noqa: E402
                      PARAM_COLUMNS, QUICK, STAR, PathLike, Resolution)
from .all_figures import FIGURES, make_all  # noqa: E402
from .basin import (BASIN_RANGE, BASIN_TOL, OUTCOME_COLORS, OUTCOMES, basin_point,  # noqa: E402
                    fig_basin)
from .feet import FOOT_READINGS, fig8  # noqa: E402
from .gait_curves import fig5  # noqa: E402
from .maps import fig_map  # noqa: E402
from .ratios import (RATIO_REFERENCE, RATIOS, WALK_COLUMNS, WALK_T1_COLUMNS,  # noqa: E402
                     fig6, fig7, length_share_params, mass_share_params, ratio_start,
                     walkable_counts)
from .sticks import FIG4_CASES, FIG4_PAPER, fig4  # noqa: E402

__all__ = ["BASE", "CLASS_COLORS", "FULL", "GAIT_COLUMNS", "PAPER", "PAPER_FIG6",
           "PARAM_COLUMNS", "QUICK", "STAR", "PathLike", "Resolution", "FIGURES", "make_all",
           "BASIN_RANGE", "BASIN_TOL", "OUTCOME_COLORS", "OUTCOMES", "basin_point", "fig_basin",
           "FOOT_READINGS", "fig8", "fig5", "fig_map", "RATIO_REFERENCE", "RATIOS",
           "WALK_COLUMNS", "WALK_T1_COLUMNS", "fig6", "fig7", "length_share_params",
           "mass_share_params", "ratio_start", "walkable_counts", "FIG4_CASES", "FIG4_PAPER",
           "fig4"]
