"""One integration step of a phase's ODE: classic RK4 and Dormand-Prince 5(4).

Both take a step of any length h from y0 with the same formula, so an event is located by
re-stepping from the start of the step with the length tau at which the guard vanishes (root
finding on tau). The located state is then a smooth function of the initial state, which keeps
the step-to-step map differentiable (Newton's method needs that; events snapped to the grid
make the map jump).
"""

from __future__ import annotations

import numpy as np
from ._jit import jit, runtime

from .dynamics import NY, geometry, rhs_phase

RK4, DOPRI5 = 0, 1
METHODS = {"rk4": RK4, "dopri5": DOPRI5}

# Workspace rows: stage derivatives k1..k7 and a stage state.
W_ROWS = 9

# Dormand-Prince 5(4) tableau.
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0,
                           -5103.0 / 18656.0)
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                          22.0 / 525.0, -1.0 / 40.0)


@jit
def rk4_step(y0, h, p, geo, phase, k, ta, out, W, M, hv):
    k1, k2, k3, k4, ys = W[0], W[1], W[2], W[3], W[8]
    # The right-hand side has one call site (numba inlines its large body once, not once per
    # stage) and always reads the stage state ys: it reads only q, q' (y[0:6]), so the first
    # stage copies those. Passing y0 or ys to the one call, or naming a row of W in a
    # variable inside the loop, would cost reference counting in the loop.
    for i in range(6):
        ys[i] = y0[i]
    for s in range(4):
        if s > 0:
            c = h if s == 3 else 0.5 * h
            for i in range(NY):
                ys[i] = y0[i] + c * W[s - 1, i]
        rhs_phase(ys, W[s], p, geo, phase, k, ta, M, hv)
    for i in range(NY):
        out[i] = y0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@jit
def dopri5_step(y0, h, p, geo, phase, k, ta, out, W, M, hv, with_error, have_k1, tol):
    """One Dormand-Prince step; returns the scaled error norm (<= 1 accepts) if with_error.

    have_k1: W[0] already holds f(y0) (first-same-as-last from the previous accepted step).
    On return W[6] holds f(out) when with_error is set.
    """
    k1, k2, k3, k4, k5, k6, k7, ys = W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[8]
    # One call site of the right-hand side, on ys, as in rk4_step.
    for s in range(7):
        if s == 0:
            if have_k1:
                continue
            for i in range(6):
                ys[i] = y0[i]
        elif s == 1:
            for i in range(NY):
                ys[i] = y0[i] + h * A21 * k1[i]
        elif s == 2:
            for i in range(NY):
                ys[i] = y0[i] + h * (A31 * k1[i] + A32 * k2[i])
        elif s == 3:
            for i in range(NY):
                ys[i] = y0[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
        elif s == 4:
            for i in range(NY):
                ys[i] = y0[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
        elif s == 5:
            for i in range(NY):
                ys[i] = y0[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i]
                                     + A65 * k5[i])
        else:
            for i in range(NY):
                out[i] = y0[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i]
                                      + B6 * k6[i])
            if not with_error:
                return 0.0
            for i in range(6):
                ys[i] = out[i]
        rhs_phase(ys, W[s], p, geo, phase, k, ta, M, hv)
    err = 0.0
    # Control the error of the mechanical state only: the smooth work integrals follow from it
    # and the kinked ones are split at their sign changes by the simulator.
    for i in range(6):
        e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
        sc = tol + tol * max(abs(y0[i]), abs(out[i]))
        v = abs(e) / sc
        if v > err:
            err = v
    return err


@jit
def step_to(method, y0, h, p, geo, phase, k, ta, out, W, M, hv, tol):
    """A step of length h without error estimate (used to land on an event)."""
    if method == RK4:
        rk4_step(y0, h, p, geo, phase, k, ta, out, W, M, hv)
    else:
        dopri5_step(y0, h, p, geo, phase, k, ta, out, W, M, hv, runtime(False), runtime(False),
                    tol)


@jit
def bare_rk4(y, p, bs, bt, k, dt, n):
    """n plain RK4 steps of the swing-phase ODE with no events: the speed ceiling for
    benchmarks/simulator.py."""
    W = np.empty((W_ROWS, NY))
    M = np.empty((3, 3))
    hv = np.empty(3)
    out = np.empty(NY)
    geo = geometry(bs, bt)
    for _ in range(n):
        rk4_step(y, dt, p, geo, 0, k, 0.0, out, W, M, hv)
        for i in range(NY):
            y[i] = out[i]
    return y
