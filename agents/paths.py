"""Where agents/ keeps its files, and the checks on where a command may write.

The bottom of agents/: every layer above (evaluation, controllers, learning, the benchmark)
names its files from here, so a folder is named once.
"""

from __future__ import annotations

import os
from pathlib import Path

AGENTS_DIR = Path(__file__).resolve().parent
REPO_DIR = AGENTS_DIR.parent
BEST_FIXED_PATH = AGENTS_DIR / "best_fixed.json"
"""The constant actions of BentKneeWalker-v0 (agents.controllers.frontier writes it)."""
BEST_FIXED_CONTINUOUS_PATH = AGENTS_DIR / "best_fixed_continuous.json"
"""The kick profiles of BentKneeWalkerContinuous-v0 (agents.controllers.kick_profile)."""
POLICIES_DIR = AGENTS_DIR / "policies"
RESULTS_DIR = AGENTS_DIR / "results"


def repo_path(path) -> str:
    """`path` relative to the repository when it lies inside it: a results file names the
    committed policies, never the folder of the clone that measured them."""
    p = Path(path).resolve()
    try:
        return p.relative_to(REPO_DIR).as_posix()
    except ValueError:
        return str(path)


def check_out_dir(out: str) -> None:
    """Refuse an --out that cannot be written before a long command runs (minutes)."""
    p = Path(out).resolve()
    while not p.exists():
        p = p.parent
    if not p.is_dir() or not os.access(p, os.W_OK):
        raise ValueError(f"--out {out}: {p} is not a writable folder")
