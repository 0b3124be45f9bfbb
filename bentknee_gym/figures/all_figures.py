"""Every figure by name (:data:`FIGURES`) and :func:`make_all`, which runs them on one sweeper."""

from __future__ import annotations

import time
from typing import Callable, Optional, Sequence

from ..sweep import Sweeper
from ._common import PathLike, _out
from .basin import fig_basin
from .feet import fig8
from .gait_curves import fig5
from .maps import fig_map
from .ratios import fig6, fig7
from .sticks import fig4

# Order matters only for speed: the map's grid holds Fig. 5's points and Fig. 6's holds
# Fig. 7's, so those come out of the cache.
FIGURES: dict[str, Callable[..., dict]] = {
    "map_alpha_k": fig_map, "fig5": fig5, "fig4": fig4, "fig6": fig6, "fig7": fig7,
    "fig8": fig8, "basin": fig_basin,
}


def make_all(out_dir: PathLike = "figures", backend: str = "process",
             workers: Optional[int] = None, quick: bool = False, *,
             address: Optional[str] = None, cache: bool = True, progress: bool = True,
             only: Optional[Sequence[str]] = None) -> dict[str, dict]:
    """Regenerate every figure (or those named in ``only``, keys of FIGURES) into out_dir.

    backend: "process" (``workers`` processes, default all cores) or "ray" (``address`` of a
    cluster, default a local instance); cache: keep finished points in out_dir/.cache so that a
    rerun or an interrupted run resumes (entries are keyed on the simulator's source, so a
    changed simulator recomputes); quick: a few points per figure. Returns, per figure, the
    paths of its PNG and CSV.
    """
    out = _out(out_dir)
    names = list(FIGURES) if only is None else list(only)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"unknown figures {unknown}; valid: {list(FIGURES)}")
    cache_path = out / ".cache" / "points.jsonl" if cache else None
    written = {}
    t_all = time.perf_counter()
    with Sweeper(backend, workers, cache=cache_path, progress=progress, address=address) as sw:
        for name in names:
            t0 = time.perf_counter()
            written[name] = FIGURES[name](out, quick=quick, sweeper=sw)
            if progress:
                print(f"{name}: {written[name]['png']} ({time.perf_counter() - t0:.1f} s)",
                      flush=True)
    if progress:
        print(f"all figures in {time.perf_counter() - t_all:.1f} s "
              f"({sw.stats.computed} points computed, {sw.stats.cached} from the cache)",
              flush=True)
    return written
