r"""Kinematic laws as numba kernels: the compiled path of :class:`RobotController.reference`.

A part controller that can be compiled says so with ``compiled() -> (kind, params)``
(a law number below and its numbers packed in one float array); when both parts can,
the robot's (ζr, ζ̇r) comes from one call of :func:`robot_reference`. The kernels repeat
the reference code's arithmetic (:mod:`.tracking`, :mod:`.ncs_polynomial`,
:mod:`nhmm.kinematics.ncs_arm`, :mod:`nhmm.kinematics.chained`); they do not raise: a
state outside the arm's chart returns ``CHART`` and the caller asks the reference code,
which raises its :class:`~nhmm.errors.ChartError` with the values. Held to the reference
at 1e-12 by ``tests/test_compiled.py``.
"""

from __future__ import annotations

import numba
import numpy as np

from nhmm.compiled import register_jitables
from nhmm.control import law_kernels
from nhmm.control.law_numbers import CIRCLE, HOLD, NCS_ARM
from nhmm.control.ncs_plan_kernel import ncs_plan

register_jitables()  # the laws' arithmetic (nhmm.control.law_kernels), before any compiles

# The law numbers (nhmm.control.law_numbers): HOLD ζr = 0; CIRCLE tracking (tracking.py);
# NCS_ARM the NCS polynomial plan of the arm (ncs_polynomial.py on an ArmChart); from
# law_kernels.FIRST the chained laws of law_kernels's table.
OK, CHART = 0, 1

# NCS arm params: T, smooth, b0, a2, a3, z_target[4], nc, c[nc], then 4 polynomials:
#   degree + 1, coefficients (low to high)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def ncs_arm(t, p, zr, zrd):  # pragma: no cover - compiled
    """:meth:`.ncs_polynomial.NCSPolynomial.reference` of the arm
    (:func:`.ncs_plan_kernel.ncs_plan`); CHART off the chart.
    """
    ok, z1, z2, d1, d2 = ncs_plan(p, 0, t)
    if not ok:
        return CHART
    zr[0], zr[1], zrd[0], zrd[1] = z1, z2, d1, d2
    return OK


@_jit
def part_reference(kind, p, t, q, zeta, has_zeta, zr, zrd):  # pragma: no cover - compiled
    """One part's compiled law ``kind`` (parameters ``p``): its (ζr, ζ̇r) into ``zr``,
    ``zrd``; returns OK, or nonzero if the state is off the part's chart.
    """
    if kind == NCS_ARM:
        return ncs_arm(t, p, zr, zrd)
    if kind == CIRCLE or kind >= law_kernels.FIRST:
        return law_kernels.part_reference(kind, p, t, q, zeta, has_zeta, zr, zrd)
    zr[:] = 0.0
    zrd[:] = 0.0
    return OK


@_jit
def robot_reference(kp, pp, ka, pa, tp, ta, q, zeta, has_zeta, zr, zrd):  # pragma: no cover
    """(ζr, ζ̇r) of the robot (4,) into zr, zrd: the platform's law ``kp`` (params ``pp``) at
    time ``tp`` on q[0:3], ζ[0:2], the arm's ``ka`` at ``ta`` on q[3:8], ζ[2:4] (each part
    on its own clock: the same t, or a governor's s for one); OK or CHART.
    """
    r = part_reference(kp, pp, tp, q[0:3], zeta[0:2], has_zeta, zr[0:2], zrd[0:2])
    if r != OK:
        return r
    return part_reference(ka, pa, ta, q[3:8], zeta[2:4], has_zeta, zr[2:4], zrd[2:4])


@_jit
def robot_at_step(kp, pp, ka, pa, tp, ta, q):  # pragma: no cover - compiled
    """The parts' re-planning before a control step (:func:`.law_kernels.part_at_step`)
    at the measured q (8,), the platform's at time ``tp``, the arm's at ``ta``: the larger
    outcome of the two (SAME, CHANGED or PLAN).
    """
    code = law_kernels.SAME
    if kp >= law_kernels.FIRST:
        code = max(code, law_kernels.part_at_step(kp, pp, tp, q[0:3]))
    if ka >= law_kernels.FIRST:
        code = max(code, law_kernels.part_at_step(ka, pa, ta, q[3:8]))
    return code


part_law = _jit(law_kernels.part_reference)
"""One part's chained law (:func:`.law_kernels.part_reference`), compiled, for a law object's
call from Python."""
part_law_at_step = _jit(law_kernels.part_at_step)
"""One part's re-planning (:func:`.law_kernels.part_at_step`), compiled, for Python."""


def warm() -> None:
    """Compile the composite kernel (or load it from numba's cache): a numba that cannot
    compile here fails at load, not in the middle of a run.
    """
    z = np.zeros(4)
    robot_reference(HOLD, z, HOLD, z, 0.0, 0.0, np.zeros(8), z, False, np.zeros(4), np.zeros(4))
