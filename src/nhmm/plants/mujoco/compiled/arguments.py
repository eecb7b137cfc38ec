"""The compiled kernels' arguments by name: a model's parameters and a robot's arrays.

- :data:`PARAMS`, a numpy record type: the model's indices and lengths the kernels read
  q, ζ, G and Ġζ with (:func:`pack`); a kernel takes one record, ``par.root_q``;
- :class:`MjViews`: the arrays of one robot's ``mjData`` a control step reads and writes;
- :class:`Workspace`: a robot's scratch and results (q, ζ, G, the starred terms, τ, ...);
- :class:`Motors`: the active velocities, their actuators and moments;
- :class:`Laws`: the robot's compiled laws and their parameters;
- :class:`ContactArrays`, :class:`Compensator`, :class:`Constraints`, :class:`SlipSetup`
  and the record type :data:`SLIP`: the contact kernels' (:mod:`.contact_kernels`)
  contacts, J̇q̇ compensator, constraint arrays, slip meter and its accumulators.

Inside compiled code each is a named tuple, built at no cost. A kernel called from
Python is handed its tuples as plain tuples in field order (``tuple(ws)``, made once)
and names them on entry (``Workspace(*ws)``): numba types a plain tuple of arrays in C
and a named one in Python, which costs 1.3 µs more per call (min of 8 repeats of 2e5
calls, 11 arrays, 2026-12-17) on a path that calls a kernel on every physics step.
Records cross into numba as a one-element array (a numpy record scalar is typed in Python,
≈ 2.5 µs a call).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from nhmm.plants.mujoco.index import ModelIndex

PARAMS = np.dtype(
    [
        ("platform", np.bool_),  # the model has the platform
        ("arm", np.bool_),  # the model has the arm
        ("gear_wheels", np.bool_),  # the controller reads θ2, θ3 at the gear wheels
        ("root_q", np.int64),  # qpos address of the free joint
        ("root_v", np.int64),  # its dof address
        ("chassis", np.int64),  # the chassis body
        ("wheel_v", np.int64, (2,)),  # dofs of the two wheels
        ("joint_q", np.int64, (3,)),  # qpos of θ1, θ2, θ3
        ("joint_v0", np.int64),  # dof of θ1
        ("phi_q", np.int64),  # qpos of φ (gear 2's cos-wheel)
        ("rho_q", np.int64),  # qpos of ρ (gear 1's input wheel)
        ("sin_q", np.int64, (2,)),  # qpos of gear 1's and gear 2's sin-wheels
        ("ball_q", np.int64, (2,)),  # qpos of the two balls' quaternions
        ("ball_v", np.int64, (2,)),  # their first dofs
        ("eta2_rows", np.int64, (8,)),  # the dofs η2 drives (G's column 3)
        ("slide_q", np.int64, (6,)),  # qpos of the six contact slides
        ("wheel_r", np.float64),  # platform wheel radius [m]
        ("half_track", np.float64),  # half the wheel track [m]
        ("a2", np.float64),  # gear ratio of train 2
        ("a3", np.float64),  # gear ratio of train 3
        ("ball_r", np.float64),  # ball radius [m]
        ("gear_r", np.float64),  # gear wheel radius [m]
        ("slide_gap", np.float64, (6,)),  # the slides' rest gaps [m]
    ],
    align=True,
)
"""A model's parameters for the kernels (:func:`pack`)."""


class MjViews(NamedTuple):
    """The arrays of one robot's ``mjData`` a control step reads and writes (views)."""

    qpos: np.ndarray
    """Positions, shape (nq,)."""
    qvel: np.ndarray
    """Velocities, shape (nv,)."""
    xmat: np.ndarray
    """Body orientations, flat, shape (nbody · 9,)."""
    bias: np.ndarray
    """``qfrc_bias``, shape (nv,)."""
    passive: np.ndarray
    """``qfrc_passive``, shape (nv,)."""
    ctrl: np.ndarray
    """Actuator controls, shape (nu,)."""


class Workspace(NamedTuple):
    """A robot's scratch arrays and results, over its ka active velocities."""

    q: np.ndarray
    """Configuration q (8,) as the controller reads it."""
    z: np.ndarray
    """ζ (4,)."""
    G: np.ndarray
    """Admissible velocity basis, shape (nv, 4)."""
    gdz: np.ndarray
    """Ġζ, shape (nv,)."""
    R: np.ndarray
    """The two balls' rotation matrices, shape (2, 3, 3) (scratch)."""
    M: np.ndarray
    """The joint-space mass matrix, shape (nv, nv) (``mj_fullM``)."""
    Q: np.ndarray
    """Q*, shape (ka, ka)."""
    Bs: np.ndarray
    """B*, shape (ka, motors)."""
    CD: np.ndarray
    """C*ζ + D*, shape (ka,)."""
    tmp: np.ndarray
    """Scratch (ka, nv)."""
    rhs: np.ndarray
    """Scratch (ka,) of the solve."""
    tau: np.ndarray
    """Motor torques τ [N m], shape (ka,)."""
    zr: np.ndarray
    """The law's ζr (4,)."""
    zrd: np.ndarray
    """The law's ζ̇r (4,)."""


class Motors(NamedTuple):
    """A robot's motors: which velocities they drive and how."""

    act: np.ndarray
    """The active ζ indices (ka,) int64."""
    B: np.ndarray
    """Actuator moments, shape (nv, ka)."""
    actuators: np.ndarray
    """The motors' actuator ids (ka,) int64 (their ``ctrl`` entries)."""


class Laws(NamedTuple):
    """A robot's compiled laws (:meth:`nhmm.control.base.RobotController.compiled_laws`)."""

    kinds: np.ndarray
    """The laws' numbers (platform, arm), shape (2,) int64."""
    platform: np.ndarray
    """The platform law's parameters."""
    arm: np.ndarray
    """The arm law's parameters."""


def pack(n: ModelIndex, a2: float, a3: float, gear_wheels: bool) -> np.ndarray:
    """A model's :data:`PARAMS`, as a one-element array.

    Args:
        n: The model's indices.
        a2: Gear ratio of train 2.
        a3: Gear ratio of train 3.
        gear_wheels: The controller reads θ2, θ3 at the gear wheels.

    Returns:
        The record, shape (1,) of dtype :data:`PARAMS` (unused entries 0).
    """
    par = np.zeros(1, dtype=PARAMS)
    p = par[0]
    p["platform"], p["arm"], p["gear_wheels"] = n.has_platform, n.has_arm, gear_wheels
    p["a2"], p["a3"] = a2, a3
    if n.has_platform:
        p["root_q"], p["root_v"], p["chassis"] = n.root_q, n.root_v, n.chassis
        p["wheel_v"] = n.wheel_v
        p["wheel_r"], p["half_track"] = n.wheel_radius, n.half_track
    if n.has_arm:
        p["joint_q"], p["joint_v0"] = n.joint_q, n.joint_v[0]
        p["phi_q"], p["rho_q"] = n.jq("gear2_cos_wheel"), n.jq("gear1_input_wheel")
        p["sin_q"] = n.jq("gear1_sin_wheel"), n.jq("gear2_sin_wheel")
        p["ball_q"], p["ball_v"] = n.ball_q, n.ball_v
        p["eta2_rows"], p["slide_q"] = n.eta2_rows, n.slide_q
        p["ball_r"], p["gear_r"] = n.ball_radius, n.gear_wheel_radius
        p["slide_gap"] = n.slide_gap
    return par


SLIP_STATS = ("lat", "lon", "gear")
"""The slips kept as (peak, sum of squares, count): lateral, longitudinal, gear."""

LAST = ("last_lat", "last_lon", "last_gear", "last_res", "last_wuse", "last_guse", "last_defl")
"""The fields of :data:`SLIP` that hold the latest measured step's values."""

SLIP_FIELDS = (
    *(f"{s}_{part}" for s in SLIP_STATS for part in ("max", "sq", "n")),
    *(f"{s}_max" for s in ("res", "wuse", "guse", "defl")),
    *LAST,
    "seen",  # bits: 1 wheel rows seen, 2 gear rows, 4 equalities, 8 elliptic use, 16 measured
)
SLIP = np.dtype([(name, np.float64) for name in SLIP_FIELDS])
"""The slip meter's accumulators since it was made, and the latest step's values.

``*_max`` are peaks of |v| [m/s] (``res``: the constraint residual's norm, ``wuse`` /
``guse``: the wheels' / gears' friction use, ``defl``: the trains' deflection [rad]),
``*_sq`` sums of squares, ``*_n`` counts; all float64, so the record is 21 float64 in this
order (the native path records its tail from :data:`LAST` on as floats).
"""

SLIP_LEN = len(SLIP_FIELDS)
"""The record's float64 entries."""
LAST_FROM = SLIP_FIELDS.index(LAST[0])
"""The index of the first :data:`LAST` field among the record's float64 entries."""


class ContactArrays(NamedTuple):
    """A step's contacts (``mjData.contact``), the first ``ncon`` rows of each array."""

    ncon: int
    """The number of contacts."""
    geom: np.ndarray
    """Their geom pairs, shape (≥ ncon, 2) int32."""
    adr: np.ndarray
    """Their first efc rows (``efc_address``), −1 for none, shape (≥ ncon,) int32."""
    dim: np.ndarray
    """Their dimensions, shape (≥ ncon,) int32."""
    friction: np.ndarray
    """Their friction coefficients (μ in column 0), shape (≥ ncon, ≥ 1)."""
    frame: np.ndarray
    """Their frames (normal, then the two tangents), shape (≥ ncon, 9)."""


class Compensator(NamedTuple):
    """The J̇q̇ compensator's geoms and its memory of the previous step's rolling rows."""

    mask: np.ndarray
    """Per geom: whether it belongs to a rolling body, shape (ngeom,) bool."""
    state: np.ndarray
    """The previous step's count of rolling contacts, −1 for none, shape (1,) int64."""
    rows: np.ndarray
    """Scratch: this step's rolling efc rows, shape (2 cap,) int32."""
    key: np.ndarray
    """Scratch: their geoms, shape (2 cap,) int32."""
    prev_key: np.ndarray
    """The previous step's geoms of its rows, shape (2 cap,) int32."""
    prevJ: np.ndarray
    """The previous step's rows of J, shape (2 cap, nv)."""


class Constraints(NamedTuple):
    """The constraint arrays the slip meter reads (``mjData.efc_*``) and the equality count."""

    vel: np.ndarray
    """Constraint velocities, shape (nefc,)."""
    force: np.ndarray
    """Constraint forces, shape (nefc,)."""
    pos: np.ndarray
    """Constraint positions (violations), shape (nefc,)."""
    ne: int
    """The number of equality rows (the trains), first in the efc arrays."""


class SlipSetup(NamedTuple):
    """What the slip meter knows of its model."""

    part: np.ndarray
    """Per geom: its part (0; 1 a wheel, 2 a gear as in :mod:`nhmm.plants.mujoco.index`),
    shape (ngeom,) int64."""
    chassis: int
    """The chassis body (0 without a platform)."""
    elliptic: bool
    """The friction cones are elliptic (the friction use is measured)."""
    unstable: np.ndarray
    """MuJoCo's diverged-state warnings (their ``mjtWarning`` numbers), int64."""
