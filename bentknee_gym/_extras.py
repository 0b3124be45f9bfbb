"""Optional dependencies: the core needs numpy, scipy, numba and gymnasium only.

A feature that needs more imports it through :func:`require`, so that a missing package is a
one-line message naming the extra that brings it, not a traceback from deep inside.
"""

from __future__ import annotations

import importlib
from types import ModuleType

# The pip name of each optional module, where it differs from the import name.
_PIP_NAME = {"PIL": "pillow", "imageio_ffmpeg": "imageio-ffmpeg", "yaml": "pyyaml",
             "stable_baselines3": "stable-baselines3"}


class MissingExtra(ImportError):
    """An optional dependency is not installed; the message names the extra to install."""


def require(module: str, extra: str, feature: str) -> ModuleType:
    """Import ``module`` for ``feature``, or raise MissingExtra naming ``extra``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.split(".")[0]
        raise MissingExtra(f"{feature} needs {_PIP_NAME.get(top, top)}: pip install "
                           f"'bentknee-gym[{extra}]'") from None
