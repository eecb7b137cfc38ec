"""The native kernels' tables by name (:mod:`.kernels`): numpy record types.

- :data:`LAYOUT`: where the kernels find MuJoCo's fields and functions, one record
  (:func:`.capi.offsets_array`): byte offsets into ``mjData`` (the field's name), into
  ``mjContact`` (``c_*``), the sizes of a contact and a warning, and the addresses of
  ``mj_step1``, ``mj_step2``, ``mj_fullM``;
- :data:`ROBOT`: one robot, a record per robot of a batch: the addresses of its
  ``MjModel``, ``MjData`` and of the arrays of its
  :class:`.compiled.step_kernels.StepKernels` (named as the fields of
  :class:`.compiled.arguments.Workspace`, ``Motors`` and ``Laws``), and its numbers;
- :data:`SIZES`: the model's sizes, shared by a batch.

Addresses and offsets are uint64 (numba turns uint64 mixed with int64 into a float).
Inside compiled code a record's fields read as attributes (``o.qpos``, ``r.tau``): a load
at a constant offset, as the slot tables these replace were. A 2 s native run of 7.1 NCS
took the same CPU time with either (new/old median 1.03, range 0.68 to 1.79: process
CPU time of 16 interleaved pairs of processes, old and new tree, on a loaded machine,
2026-12-17).
"""

import numpy as np

from nhmm.plants.mujoco.compiled.arguments import Workspace

DATA_FIELDS = (
    "time", "qpos", "qvel", "ctrl", "xmat", "qfrc_bias", "qfrc_passive", "actuator_force",
    "efc_J", "efc_aref", "efc_vel", "efc_force", "efc_pos", "contact", "ncon", "nefc", "ne",
    "warning",
)  # fmt: skip
"""The ``mjData`` fields the kernels read (their byte offsets)."""
CONTACT_FIELDS = ("geom", "efc_address", "dim", "frame", "friction")
"""The ``mjContact`` fields the kernels read (offsets ``c_*`` in a contact)."""
FUNCTIONS = (
    "mj_step1", "mj_step2", "mj_fullM", "mj_fwdActuation", "mj_fwdAcceleration", "mj_fwdConstraint",
)  # fmt: skip
"""The C functions the kernels call (their addresses)."""

_U64 = np.uint64
LAYOUT = np.dtype(
    [(f, _U64) for f in DATA_FIELDS]
    + [("c_" + f, _U64) for f in CONTACT_FIELDS]
    + [("c_size", _U64), ("w_size", _U64), ("w_number", _U64)]
    + [(f, _U64) for f in FUNCTIONS]
)
"""MuJoCo's layout for the kernels: offsets [bytes] and function addresses."""

ROBOT_ARRAYS = (
    ("f8", Workspace._fields),
    ("f8", ("B", "law_platform", "law_arm", "prevJ", "gov")),
    ("i8", ("act", "actuators", "law_kinds", "part", "state", "unstable")),
    ("i4", ("rows", "key", "prev_key")),
    ("?", ("mask",)),
)
"""The robot's arrays the table holds the addresses of, by element type.

The records ``par`` and ``acc`` apart, and ``gov_log``: a governed robot's logged (λ, s, λ̇)
rows (:mod:`.cruise`).
"""

ROBOT = np.dtype(
    [("m", _U64), ("d", _U64), ("par", _U64), ("acc", _U64), ("gov_log", _U64)]
    + [(name, _U64) for _, names in ROBOT_ARRAYS for name in names]
    + [
        ("compensate", np.bool_),  # restore the J̇q̇ term of the rolling contacts
        ("has_platform", np.bool_),
        ("governed", np.bool_),  # its governor cruises natively (.cruise; gov, gov_log)
        ("replans", np.bool_),  # a law re-plans from measurements (its check each step)
        ("elliptic", np.bool_),  # elliptic friction cones
        ("chassis", np.int64),  # the chassis body (0 without a platform)
        ("unstable0", np.int64),  # MuJoCo's diverged-state warnings at the last reset
        ("n_unstable", np.int64),  # entries of ``unstable``
        ("n_law_platform", np.int64),  # parameters of the platform law
        ("n_law_arm", np.int64),  # parameters of the arm law
        ("km", np.float64),  # the exact linearization's gain [1/s]
        ("inv_h", np.float64),  # 1 / physics step [1/s]
    ],
    align=True,
)
"""One robot's row of the native table: addresses (uint64) and numbers."""

SIZES = np.dtype(
    [(f, np.int64) for f in ("nq", "nv", "nu", "nbody", "ngeom", "ka", "cap", "nwarn")]
)
"""The model's sizes (a batch's robots share them); ``ka``: active velocities, ``cap``:
contacts the workspace holds, ``nwarn``: MuJoCo's warning kinds."""
