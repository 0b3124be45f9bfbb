"""Validated configuration of the walker and the geometry derived from it.

Every value of the model (docs/model.md) is a field of :class:`WalkerParams`, with the paper's
Table 1 as defaults. Angles are in degrees here, at the user-facing edge; everything computed
from them (``alpha_rad``, the support-leg offsets ``beta_shank``/``beta_thigh``) is in radians.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

KNEE_MODES = ("free", "locked")
FOOT_GEOMETRIES = ("shank_axis", "chord", "below_tip")
"""Where the foot's arc (radius R) sits on the shank; see ``WalkerParams.foot_geometry``."""
FOOT_IMPACTS = ("contact", "tip")
"""Where the heel-strike impulse acts; see ``WalkerParams.foot_impact``."""
CONTACT_MODES = ("ideal", "unilateral")
"""How the support foot holds the ground; see ``WalkerParams.contact``."""
ALPHA_MAX_DEG = 30.0
STEP_TIMEOUT_MAX = 60.0
"""Largest step_timeout [s]: a walking step takes about 0.6 s, and a walker that has not struck
the ground in a minute has fallen; the gait search and a failing step cost time in proportion."""

# Index of each value in the flat float64 array the numba kernels take (see ``to_array``).
P_LT, P_LS, P_MT, P_MS, P_AT, P_AS, P_IT, P_IS, P_MH, P_G, P_SLOPE, P_R, P_GAMMA3, P_HIP_AFTER_LOCK, \
    P_KNEES_LOCKED, P_HIP_MIN, P_STEP_TIMEOUT, P_BACKWARD, P_FOOT_PAR, P_FOOT_PERP, \
    P_IMPACT_TIP, P_UNILATERAL, P_FRICTION = range(23)
N_PARAMS = 23


def number(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf, *,
           lo_open: bool = False, hi_open: bool = False, unit: str = "") -> float:
    """value as a float, or a one-line ValueError naming the parameter and its valid range.

    The one validator of numbers given by a user: WalkerParams' fields, the environments'
    arguments and the disturbances. lo_open/hi_open exclude an end; unit (or any words about
    the range) is printed after it. bools are refused although Python counts them as ints.
    """
    ok = not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
    v = float(value) if ok else math.nan
    if not ok or not math.isfinite(v) or (v <= lo if lo_open else v < lo) \
            or (v >= hi if hi_open else v > hi):
        rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
        raise ValueError(f"{name} must be a finite number in {rng}{' ' + unit if unit else ''}, "
                         f"got {value!r}")
    return v


@dataclass(frozen=True)
class WalkerParams:
    """The planar four-link bent-knee walker of the paper, every value a field.

    Lengths in m, masses in kg, inertias in kg m^2 about each link's own centre of mass, angles in
    degrees. Defaults are the paper's Table 1 with its headline controller (k = 8 N m/rad,
    gamma3 = 0.15 N m s/rad, alpha = 10 deg, point feet, level ground).

    Validated on construction: a bad value raises ValueError naming the field and its range.
    """

    thigh_length: float = 0.4
    """l_t: hip to knee [m]."""
    shank_length: float = 0.4
    """l_s: knee to shank tip [m]."""
    thigh_mass: float = 2.0
    """m_t [kg]."""
    shank_mass: float = 2.0
    """m_s [kg]."""
    thigh_com: float = 0.2
    """a_t: thigh centre of mass, measured from the hip [m]."""
    shank_com: float = 0.2
    """a_s: shank centre of mass, measured from the knee [m]."""
    thigh_inertia: float = 0.027
    """I_t about the thigh's centre of mass [kg m^2]."""
    shank_inertia: float = 0.027
    """I_s about the shank's centre of mass [kg m^2]."""
    hip_mass: float = 0.0
    """m_h: point mass at the hip [kg]."""
    gravity: float = 9.81
    """g [m/s^2]."""
    slope: float = 0.0
    """Ground slope [deg], downhill positive (the walker walks down a positive slope)."""
    k: float = 8.0
    """Hip feedback gain of T2 = -k * theta3 [N m/rad]."""
    gamma3: float = 0.15
    """Swing-knee damper, T3 = -gamma3 * (dtheta3 - dtheta2) [N m s/rad]."""
    alpha: float = 10.0
    """Bend angle [deg]: knee flexion held by the support leg's brake, and the flexion at which the
    swing knee locks."""
    foot_radius: float = 0.0
    """R: radius of the circular foot arc [m] (where it sits: ``foot_geometry``); 0 is the
    point foot, the same for every geometry."""
    foot_geometry: str = "shank_axis"
    """Where the massless foot arc is fixed to the shank (the paper says only "a circular curve
    foot is rigidly attached to the distal link"):
    'shank_axis': the arc passes through the shank tip, its centre on the shank axis R above
    the tip (the knee-to-lowest-point length is l_s with the shank upright);
    'chord': the arc passes through the shank tip, its centre R above the tip on the
    foot-to-hip chord of the leg bent at ``alpha`` (the knee-to-lowest-point length is l_s with
    the bent leg standing on its chord);
    'below_tip': the arc's centre at the shank tip, so the foot lengthens the leg by R."""
    foot_impact: str = "contact"
    """Where the heel-strike impulse acts. 'contact': at the arc's contact point, the new
    support foot rolling from the instant of impact (momentum about the contact conserved).
    'tip': at the shank tip, as the point-foot impact equations have it (momentum about the
    tip conserved, the new support leg pivoting about its tip); the rolling dynamics then starts
    from those rates, so this reading does not conserve the impact's projection exactly."""
    contact: str = "ideal"
    """How the support foot holds the ground. 'ideal': it never lifts off or slips (the
    model's assumption; the force it needs is still reported). 'unilateral': a support foot
    the ground would have to pull down (normal force or impulse below 0) is the fall
    'lift_off', one that needs more than ``friction`` times the normal force (or impulse)
    along the ground is the fall 'slip' (docs/contact.md)."""
    friction: float = 0.6
    """mu: Coulomb friction coefficient of foot and ground, used with contact='unilateral'
    (ordinary floors give about 0.5-0.8)."""
    hip_torque_after_lock: bool = False
    """Keep T2 = -k theta3 on after the swing knee locks (the paper's eq. 5 has it off)."""
    knees: str = "free"
    """'free': the paper's walker. 'locked': both legs rigid at flexion alpha at all times
    (alpha = 0 gives the compass-gait walker); mid-swing scuffing is then ignored, as in that
    literature."""
    hip_min_height: float = 0.5
    """Fall threshold: the hip below this fraction of the leg length (l_t + l_s) above the ground."""
    step_timeout: float = 5.0
    """Fall threshold: no heel strike within this many seconds of the last one [s]."""
    backward_limit: float = 0.2
    """Fall threshold: the hip more than this fraction of the leg length behind where it was at
    the last heel strike."""

    def __post_init__(self) -> None:
        inf = math.inf
        for name in ("thigh_length", "shank_length"):
            number(name, getattr(self, name), 0.0, inf, lo_open=True, hi_open=True)
        for name in ("thigh_mass", "shank_mass", "thigh_inertia", "shank_inertia", "hip_mass",
                     "gamma3"):
            number(name, getattr(self, name), 0.0, inf, hi_open=True)
        number("thigh_com", self.thigh_com, 0.0, self.thigh_length,
               unit="(0 to thigh_length, from the hip)")
        number("shank_com", self.shank_com, 0.0, self.shank_length,
               unit="(0 to shank_length, from the knee)")
        number("gravity", self.gravity, 0.0, inf, lo_open=True, hi_open=True)
        number("slope", self.slope, -45.0, 45.0, lo_open=True, hi_open=True, unit="degrees")
        number("k", self.k, -inf, inf, lo_open=True, hi_open=True, unit="N m/rad")
        number("alpha", self.alpha, 0.0, ALPHA_MAX_DEG, unit="degrees")
        number("foot_radius", self.foot_radius, 0.0, inf, hi_open=True, unit="m")
        number("hip_min_height", self.hip_min_height, 0.0, 1.0, hi_open=True)
        number("step_timeout", self.step_timeout, 0.0, STEP_TIMEOUT_MAX, lo_open=True, unit="s")
        number("backward_limit", self.backward_limit, 0.0, inf, lo_open=True, hi_open=True)
        number("friction", self.friction, 0.0, inf, lo_open=True, hi_open=True)
        if self.contact not in CONTACT_MODES:
            raise ValueError(f"contact must be one of {CONTACT_MODES}, got {self.contact!r}")
        if not isinstance(self.hip_torque_after_lock, (bool, np.bool_)):
            raise ValueError(
                f"hip_torque_after_lock must be True or False, got {self.hip_torque_after_lock!r}")
        if self.foot_geometry not in FOOT_GEOMETRIES:
            raise ValueError(f"foot_geometry must be one of {FOOT_GEOMETRIES}, "
                             f"got {self.foot_geometry!r}")
        if self.foot_impact not in FOOT_IMPACTS:
            raise ValueError(f"foot_impact must be one of {FOOT_IMPACTS}, "
                             f"got {self.foot_impact!r}")
        if self.knees not in KNEE_MODES:
            raise ValueError(f"knees must be one of {KNEE_MODES}, got {self.knees!r}")
        if self.total_mass <= 0.0:
            raise ValueError("the walker needs mass: thigh_mass, shank_mass and hip_mass are all 0")
        if self.knees == "free":
            # A free knee with a massless, inertia-free shank makes the swing mass matrix singular.
            if self.shank_mass == 0.0 and self.shank_inertia == 0.0:
                raise ValueError("with knees='free', shank_mass and shank_inertia cannot both be 0 "
                                 "(shank_mass must be > 0 or shank_inertia > 0)")
            if self.thigh_inertia == 0.0 and self.thigh_mass == 0.0 and self.shank_mass == 0.0:
                raise ValueError("with knees='free', the swing thigh needs mass or inertia "
                                 "(thigh_mass, thigh_inertia or shank_mass > 0)")

    # Derived geometry -------------------------------------------------------------------------
    @property
    def leg_length(self) -> float:
        """l_t + l_s [m]."""
        return self.thigh_length + self.shank_length

    @property
    def total_mass(self) -> float:
        """m of eq. 7: both legs and the hip mass [kg]."""
        return 2.0 * (self.thigh_mass + self.shank_mass) + self.hip_mass

    @property
    def alpha_rad(self) -> float:
        return math.radians(self.alpha)

    @property
    def slope_rad(self) -> float:
        return math.radians(self.slope)

    def replace(self, **changes: Any) -> "WalkerParams":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_array(self) -> np.ndarray:
        """The flat float64 array the numba kernels take (indices P_* of this module)."""
        p = np.zeros(N_PARAMS)
        p[P_LT], p[P_LS] = self.thigh_length, self.shank_length
        p[P_MT], p[P_MS] = self.thigh_mass, self.shank_mass
        p[P_AT], p[P_AS] = self.thigh_com, self.shank_com
        p[P_IT], p[P_IS] = self.thigh_inertia, self.shank_inertia
        p[P_MH], p[P_G] = self.hip_mass, self.gravity
        p[P_SLOPE], p[P_R], p[P_GAMMA3] = self.slope_rad, self.foot_radius, self.gamma3
        p[P_HIP_AFTER_LOCK] = 1.0 if self.hip_torque_after_lock else 0.0
        p[P_KNEES_LOCKED] = 1.0 if self.knees == "locked" else 0.0
        p[P_HIP_MIN] = self.hip_min_height * self.leg_length
        p[P_STEP_TIMEOUT] = self.step_timeout
        p[P_BACKWARD] = self.backward_limit * self.leg_length
        p[P_FOOT_PAR], p[P_FOOT_PERP] = self.foot_offset
        p[P_IMPACT_TIP] = 1.0 if self.foot_impact == "tip" else 0.0
        p[P_UNILATERAL] = 1.0 if self.contact == "unilateral" else 0.0
        p[P_FRICTION] = self.friction
        return p

    @property
    def foot_offset(self) -> tuple[float, float]:
        """(c_par, c_perp): the foot arc's centre relative to the knee in the shank's frame [m],
        c_par along the knee-to-tip axis and c_perp along the forward normal of that axis
        (for a swing shank at down-angle theta3: C - K = c_par u(theta3) + c_perp u'(theta3),
        u(a) = (sin a, -cos a), u'(a) = (cos a, sin a))."""
        ls, R = self.shank_length, self.foot_radius
        if self.foot_geometry == "shank_axis":
            return ls - R, 0.0
        if self.foot_geometry == "below_tip":
            return ls, 0.0
        # 'chord': C = tip + R along the tip-to-hip chord, which is the shank axis turned back
        # by beta_shank: C - K = l_s u(th3) - R u(th3 + beta_shank).
        _, bs, _ = bend_offsets(self.thigh_length, ls, self.alpha_rad)
        return ls - R * math.cos(bs), -R * math.sin(bs)

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]


def bend_offsets(thigh_length: float, shank_length: float, alpha_rad: float) -> tuple[float, float, float]:
    """Split the knee flexion alpha of a rigid bent leg between its two links.

    Returns (chord, beta_shank, beta_thigh): the foot-to-hip chord length and the angles between
    the chord and the shank and thigh. The knee sits ahead of the chord, at the perpendicular
    distance l_s sin(beta_shank) = l_t sin(beta_thigh), and beta_shank + beta_thigh = alpha.
    """
    lt, ls = thigh_length, shank_length
    chord = math.sqrt(lt * lt + ls * ls + 2.0 * lt * ls * math.cos(alpha_rad))
    if alpha_rad == 0.0:
        return chord, 0.0, 0.0
    # Angle at the foot between shank and chord, from the triangle foot-knee-hip.
    beta_shank = math.atan2(lt * math.sin(alpha_rad), ls + lt * math.cos(alpha_rad))
    return chord, beta_shank, alpha_rad - beta_shank
