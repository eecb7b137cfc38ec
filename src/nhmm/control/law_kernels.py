r"""Compiled laws, written once: each law's per-step arithmetic, on both paths.

A bundled law whose step can run in compiled code is a
:class:`~nhmm.control.kernel_part.KernelPart`: its numbers, and its state if it has one,
live in one float array ``p`` (the chart's head of
:func:`~nhmm.kinematics.chart_kernels.chart_head`, then the law's own numbers, from
``p[2]``), and its arithmetic in plain functions marked :func:`nhmm.compiled.jitable`, in
the law's own module:

- ``u(p, t, x) -> (u1, u2)``: the chained inputs at the law's clock t and chained state x;
- ``du(p, t, x, xd) -> (u̇1, u̇2)``: their rate along the chained rates ẋ = ``xd``;
- for a law that re-plans, ``at_step(p, t, x) -> code``: before a control step, with the
  measured state; it writes its new mode into ``p`` and returns :data:`SAME`,
  :data:`CHANGED`, or :data:`PLAN`: a new plan is due that the law computes in Python
  (:meth:`~nhmm.control.kernel_part.KernelPart.plan`: a pole placement, a polynomial
  fit; rare, at the law's events), and the native loop hands the step back to Python for
  it (status ``REPLAN`` of :mod:`nhmm.plants.mujoco.native.kernels`).

:func:`part_reference` and :func:`part_at_step` dispatch on the law's number (this
module's table). The reference path calls them as Python; the kernel module
:mod:`nhmm.control.kernels` compiles them into the native loop and the per-step kernels,
and a law object calls its compiled entry when the compiled path is on. Either way the
same lines run, and the state in ``p`` is the same array the native loop writes: a run
that goes native and back to Python keeps its plan.

A user's law keeps the per-step Python path (:mod:`nhmm.control.protocol`): the table
holds the bundled laws only.
"""

from __future__ import annotations

import math

import numpy as np

from nhmm.compiled import jitable
from nhmm.control.astolfi import astolfi_du, astolfi_u
from nhmm.control.astolfi_correcting import (
    astolfi_correcting_at_step,
    astolfi_correcting_du,
    astolfi_correcting_u,
)
from nhmm.control.astolfi_restarts import (
    restarting_at_step,
    restarting_du,
    restarting_time_to_jump,
    restarting_u,
)
from nhmm.control.homogeneous import homogeneous_du, homogeneous_eval, homogeneous_u
from nhmm.control.law_numbers import (  # noqa: F401 (FIRST: for the kernels)
    ASTOLFI,
    ASTOLFI_CORRECTING,
    ASTOLFI_RESTARTS,
    CHANGED,
    CIRCLE,
    FIRST,
    HOMOGENEOUS,
    NCS_CORRECTING,
    NCS_ITERATIVE,
    PLAN,
    POMET,
    SAME,
    SAMPLED_STEERING,
    SAMSON,
    SINUSOIDAL,
    ZHANG_HIRSCHORN,
)
from nhmm.control.ncs_correcting import (
    ncs_correcting_at_step,
    ncs_correcting_du,
    ncs_correcting_u,
)
from nhmm.control.ncs_iterative import ncs_iterative_at_step, ncs_iterative_du, ncs_iterative_u
from nhmm.control.pomet import pomet_du, pomet_u
from nhmm.control.sampled_steering import (
    sampled_at_step,
    sampled_du,
    sampled_time_to_jump,
    sampled_u,
)
from nhmm.control.samson import samson_du, samson_eval, samson_u
from nhmm.control.sinusoidal import (
    sinusoidal_at_step,
    sinusoidal_du,
    sinusoidal_time_to_jump,
    sinusoidal_u,
)
from nhmm.control.tracking import circle_reference
from nhmm.control.zhang_hirschorn import zh_chained_time_to_jump, zh_reference, zh_time_to_jump
from nhmm.kinematics.chart_kernels import (
    AT_CODE,
    AT_T,
    chained_rhs,
    inputs_from_zeta,
    qdot,
    to_chained,
    zeta_from_inputs,
    zeta_from_inputs_dot,
)

OK, CHART = 0, 1
"""What :func:`part_reference` returns: ζr written, or the state is off the arm's chart."""


@jitable
def law_u(kind: int, p: np.ndarray, t: float, x: np.ndarray) -> tuple:
    """The inputs (u1, u2) of chained law ``kind``."""
    if kind == ASTOLFI:
        return astolfi_u(p, t, x)
    if kind == ASTOLFI_RESTARTS:
        return restarting_u(p, t, x)
    if kind == NCS_CORRECTING:
        return ncs_correcting_u(p, t, x)
    if kind == ASTOLFI_CORRECTING:
        return astolfi_correcting_u(p, t, x)
    if kind == NCS_ITERATIVE:
        return ncs_iterative_u(p, t, x)
    if kind == SAMSON:
        return samson_u(p, t, x)
    if kind == HOMOGENEOUS:
        return homogeneous_u(p, t, x)
    if kind == POMET:
        return pomet_u(p, t, x)
    if kind == SINUSOIDAL:
        return sinusoidal_u(p, t, x)
    if kind == SAMPLED_STEERING:
        return sampled_u(p, t, x)
    return 0.0, 0.0


@jitable
def law_du(kind: int, p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """The rate (u̇1, u̇2) of chained law ``kind`` along ẋ = ``xd``."""
    if kind == ASTOLFI:
        return astolfi_du(p, t, x, xd)
    if kind == ASTOLFI_RESTARTS:
        return restarting_du(p, t, x, xd)
    if kind == NCS_CORRECTING:
        return ncs_correcting_du(p, t, x, xd)
    if kind == ASTOLFI_CORRECTING:
        return astolfi_correcting_du(p, t, x, xd)
    if kind == NCS_ITERATIVE:
        return ncs_iterative_du(p, t, x, xd)
    if kind == SAMSON:
        return samson_du(p, t, x, xd)
    if kind == HOMOGENEOUS:
        return homogeneous_du(p, t, x, xd)
    if kind == POMET:
        return pomet_du(p, t, x, xd)
    if kind == SINUSOIDAL:
        return sinusoidal_du(p, t, x, xd)
    if kind == SAMPLED_STEERING:
        return sampled_du(p, t, x, xd)
    return 0.0, 0.0


@jitable
def law_u_du(kind: int, p: np.ndarray, t: float, x: np.ndarray, xd: np.ndarray) -> tuple:
    """(u1, u2, u̇1, u̇2) of chained law ``kind`` along ẋ = ``xd``, when ẋ is known before u
    (the measured ζ's): a law whose inputs and rates share their arithmetic (a norm, its
    rate) evaluates it once; the others are :func:`law_u` then :func:`law_du`, the same
    numbers either way.
    """
    if kind == SAMSON:
        return samson_eval(p, t, x, xd)
    if kind == HOMOGENEOUS:
        return homogeneous_eval(p, t, x, xd)
    u1, u2 = law_u(kind, p, t, x)
    d1, d2 = law_du(kind, p, t, x, xd)
    return u1, u2, d1, d2


@jitable
def law_at_step(kind: int, p: np.ndarray, t: float, x: np.ndarray) -> int:
    """Law ``kind``'s re-planning before a control step: SAME, CHANGED or PLAN."""
    if kind == ASTOLFI_RESTARTS:
        return restarting_at_step(p, t, x)
    if kind == NCS_CORRECTING:
        return ncs_correcting_at_step(p, t, x)
    if kind == ASTOLFI_CORRECTING:
        return astolfi_correcting_at_step(p, t, x)
    if kind == NCS_ITERATIVE:
        return ncs_iterative_at_step(p, t, x)
    if kind == SINUSOIDAL:
        return sinusoidal_at_step(p, t, x)
    if kind == SAMPLED_STEERING:
        return sampled_at_step(p, t, x)
    return SAME


@jitable
def law_time_to_jump(kind: int, p: np.ndarray, t: float, x: np.ndarray) -> float:
    """Clock time [s] from t to the next jump of ζr law ``kind`` predicts at chained state
    x (its ``time_to_jump``, for the governor); inf for a law that predicts none. A law in
    q on the platform (Zhang–Hirschorn) reads the pose back from x: :func:`part_time_to_jump`
    at q gives its Python method's σ to the last bit.
    """
    if kind == ASTOLFI_RESTARTS:
        return restarting_time_to_jump(p, t, x)
    if kind == ZHANG_HIRSCHORN:
        return zh_chained_time_to_jump(p, t, x)
    if kind == SINUSOIDAL:
        return sinusoidal_time_to_jump(p, t, x)
    if kind == SAMPLED_STEERING:
        return sampled_time_to_jump(p, t, x)
    return math.inf


@jitable
def part_time_to_jump(kind: int, p: np.ndarray, t: float, q: np.ndarray) -> float:
    """:func:`law_time_to_jump` of law ``kind`` at the part's q (a law in q at q itself, as
    :func:`part_reference`); NaN off the arm's chart. What the laws' ``time_to_jump``
    methods return, for the governor.
    """
    if kind < FIRST:  # hold, tracking, a plan in q: no jumps
        return math.inf
    if kind == ZHANG_HIRSCHORN:
        return zh_time_to_jump(p, t, q)
    x = np.empty(int(p[1]))
    if not to_chained(p, q, x):
        return math.nan
    return law_time_to_jump(kind, p, t, x)


@jitable
def part_reference(
    kind: int,
    p: np.ndarray,
    t: float,
    q: np.ndarray,
    zeta: np.ndarray,
    has_zeta: bool,
    zr: np.ndarray,
    zrd: np.ndarray,
) -> int:
    """(ζr, ζ̇r) of law ``kind`` (parameters ``p``) at the part's q into ``zr``, ``zrd``;
    ζ̇r along the part velocities ``zeta`` (ζr itself if not ``has_zeta``). Returns OK,
    or CHART off the arm's chart (nothing written).

    The chained law through its chart: x of q; u(t, x); ζr = the chart's map of u; ẋ of
    the actual ζ; u̇ along ẋ; ζ̇r = the map's rate along q̇ (as
    :meth:`nhmm.control.protocol.ChainedController.reference`).
    """
    if kind == CIRCLE:  # laws in q (no chained form)
        return circle_reference(p, t, q, zeta, has_zeta, zr, zrd)
    if kind == ZHANG_HIRSCHORN:
        return zh_reference(p, t, q, zeta, has_zeta, zr, zrd)
    n = int(p[1])
    buf = np.empty(2 * n + q.shape[0])  # x, ẋ, q̇: one allocation
    x, xd, qd = buf[:n], buf[n : 2 * n], buf[2 * n :]
    if not to_chained(p, q, x):
        return CHART
    if has_zeta:  # ẋ of the measured ζ, known before u: u and u̇ in one evaluation
        a1, a2 = inputs_from_zeta(p, q, x, zeta)
        chained_rhs(x, a1, a2, xd)
        u1, u2, w1, w2 = law_u_du(kind, p, t, x, xd)
        zr[0], zr[1] = zeta_from_inputs(p, q, x, u1, u2)
        z1, z2 = zeta[0], zeta[1]
    else:  # ẋ along ζr itself
        u1, u2 = law_u(kind, p, t, x)
        z1, z2 = zeta_from_inputs(p, q, x, u1, u2)
        zr[0], zr[1] = z1, z2
        a1, a2 = inputs_from_zeta(p, q, x, zr)
        chained_rhs(x, a1, a2, xd)
        w1, w2 = law_du(kind, p, t, x, xd)
    qdot(p, q, z1, z2, qd)
    d1, d2 = zeta_from_inputs_dot(p, q, x, qd, (u1, u2), (w1, w2))
    zrd[0], zrd[1] = d1, d2
    return OK


@jitable
def part_at_step(kind: int, p: np.ndarray, t: float, q: np.ndarray) -> int:
    """Law ``kind``'s :func:`law_at_step` at the part's measured q: SAME, CHANGED or PLAN
    (SAME off the chart: the step that follows reports it). Once per instant: a second
    call at the same t returns the first's outcome (the native loop that handed a step
    to Python for a plan asks again when it takes the step back).
    """
    if p[AT_T] == t:
        return int(p[AT_CODE])
    x = np.empty(int(p[1]))
    code = law_at_step(kind, p, t, x) if to_chained(p, q, x) else SAME
    p[AT_T], p[AT_CODE] = t, code
    return code
