"""The governor's search for λ̇ on the mujoco plant, written once for both paths: the
limits' excess along the step's torque line (:func:`line_excess`, :mod:`.traction`'s
formula), the chord of the solved forces (:func:`chord_slope`) and the choice among exact
solves (:func:`decide`, :meth:`.governing.Governing.torque`'s).

The exact solves are the one call that differs: :func:`nhmm.control.retiming.evaluate`
of the search's problem, a Python callable on the reference path (:class:`.traction
.TractionLimits` on a scratch ``mjData``), MuJoCo's C functions in compiled code
(:mod:`nhmm.plants.mujoco.native.govern`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from nhmm.compiled import jitable
from nhmm.control.retiming import evaluate, nearest_rate
from nhmm.kinematics.robot import robot_qdot

REFINE = 12
"""Most exact solves of the contact forces when the governor looks for its limit."""
SEARCH_SPAN = 5.0
"""How far below holding and the target [1/s of λ̇] the exact search looks when holding
does not keep the margins (a feasible λ̇ is near them: λ̇ ζr is the feed-forward a
braking or speeding up of the re-timing asks)."""
REFINE_TOL = 1e-3
"""The governor stops looking once its feasible choice is within this (scaled) excess of
the limit."""


@jitable
def line_excess(
    tau0: np.ndarray, tau1: np.ndarray, lim_t: np.ndarray, f0: np.ndarray, slope: np.ndarray,
    mu: np.ndarray, norm: np.ndarray, mf: float, active: bool, lam_dot: float,
) -> float:  # fmt: skip
    """The largest scaled excess over the limits at λ̇ (:mod:`.traction`'s formula): the
    torques τ₀ + λ̇ τ₁ (m,) against ``lim_t`` (m,), and with ``active`` the contacts'
    forces f0 + λ̇ ``slope`` (k, 3: normal, two tangential) against ``mf`` μ f_n, scaled
    by ``norm`` (k,) = μ max(|f̄_n|, 1e-9). At most 0 when every limit holds.
    """
    tau_x = -math.inf
    for i in range(tau0.shape[0]):
        v = abs(tau0[i] + lam_dot * tau1[i]) / lim_t[i]
        if v > tau_x:
            tau_x = v
    tau_x -= 1.0
    if not active:
        return tau_x
    cone = -math.inf
    for k in range(f0.shape[0]):
        fn = f0[k, 0] + lam_dot * slope[k, 0]
        ft = math.hypot(f0[k, 1] + lam_dot * slope[k, 1], f0[k, 2] + lam_dot * slope[k, 2])
        c = (ft - mf * mu[k] * fn) / norm[k]
        if c > cone:
            cone = c
    return tau_x if tau_x >= cone else cone


@jitable
def lag_ahead(
    q: np.ndarray, z: np.ndarray, zg: np.ndarray, a2: float, a3: float, km: float
) -> np.ndarray:
    """Where the robot at q (8,) moving at ζ = ``z`` (4,) will be once its lag behind the
    command ζ_g = ``zg`` has decayed: the exact linearization's error e = ζ − ζ_g decays as
    e^{−Km t}, which moves q by G(q) e / Km more (gear ratios a2, a3); shape (8,).
    """
    v = robot_qdot(q, z[0] - zg[0], z[1] - zg[1], z[2] - zg[2], z[3] - zg[3], a2, a3)
    out = np.empty(8)
    for i in range(8):
        out[i] = q[i] + v[i] / km
    return out


@jitable
def chord_slope(f: np.ndarray, f0: np.ndarray, lam_dot: float, slope: np.ndarray) -> None:
    """The chord from the forces ``f0`` at λ̇ = 0 to ``f`` solved at ``lam_dot`` (k, 3) into
    ``slope`` (unchanged at λ̇ = 0).
    """
    if lam_dot != 0.0:
        for k in range(f.shape[0]):
            for j in range(3):
                slope[k, j] = (f[k, j] - f0[k, j]) / lam_dot


@jitable
def refine(exact: Any, a: float, ga: float, b: float, gb: float) -> float:
    """The feasible end nearest the target b (excess ``gb`` > 0) from a feasible a (``ga``
    <= 0), by regula falsi (Illinois) on at most :data:`REFINE` exact solves.
    """
    side = 0
    for _ in range(REFINE):
        c = b - gb * (b - a) / (gb - ga)
        gc = evaluate(exact, c)
        if gc <= 0.0:
            a, ga = c, gc
            if side == -1:
                gb *= 0.5
            side = -1
            if gc > -REFINE_TOL:
                break
        else:
            b, gb = c, gc
            if side == 1:
                ga *= 0.5
            side = 1
    return a


@jitable
def decide(
    exact: Any, active: bool, lo: float, hi: float, hold: float, brake: float, grow: bool,
    iterations: int,
) -> float:  # fmt: skip
    """λ̇ of a control step that does not cruise (:meth:`.governing.Governing.torque`): the
    target is ``hi`` when holding keeps the cruise margins (``grow``) else ``hold``, at
    most the braking target ``brake`` (not below ``lo``). ``exact``: the excess by exact
    solves (with ``active``), else along the torque line alone (``iterations``: its
    search's, :data:`nhmm.control.retiming.SEARCH_ITERATIONS`). The target if it fits;
    else between holding and it (:func:`refine`) if holding fits; else the feasible λ̇
    nearest the target within :data:`SEARCH_SPAN` below them, or the least violation.
    """
    target = hi if grow else hold
    target = min(target, max(brake, lo))
    if not active:  # torques only: exact along the line
        return nearest_rate(lo, hi, exact, min(max(target, lo), hi), iterations)
    g_target = evaluate(exact, target)
    if g_target <= 0.0:
        return target
    g_hold = evaluate(exact, hold)
    if g_hold <= 0.0:
        return refine(exact, hold, g_hold, target, g_target)
    low = max(lo, min(hold, target) - SEARCH_SPAN)
    return nearest_rate(low, hi, exact, min(max(target, low), hi), REFINE)
