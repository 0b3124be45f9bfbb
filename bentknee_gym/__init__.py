"""bentknee-gym: the self-excited bent-knee biped walker, its simulator and Gymnasium envs.

Public API: :class:`WalkerParams`, :func:`find_gait`, :func:`simulate`, :class:`Walker`,
:class:`AnkleTorque`; importing the package registers the Gymnasium environments
``BentKneeWalker-v0`` and ``BentKneeWalkerContinuous-v0``.
"""

from .params import WalkerParams
from .simulator import AnkleTorque, StepResult, Walker
from .gait import Gait, find_gait, simulate
from .events import FALL_NAMES

try:  # the one place the version is written is pyproject.toml
    from importlib.metadata import PackageNotFoundError, version as _version

    __version__ = _version("bentknee-gym")
except PackageNotFoundError:  # pragma: no cover  (a source tree that was never installed)
    __version__ = "0+unknown"

__all__ = ["WalkerParams", "AnkleTorque", "StepResult", "Walker", "simulate", "Gait",
           "find_gait", "FALL_NAMES", "__version__"]

try:  # the environments need gymnasium, a core dependency; keep the simulator importable alone
    from .envs import register_envs as _register_envs
except ImportError:  # pragma: no cover
    _register_envs = None
if _register_envs is not None:
    _register_envs()
