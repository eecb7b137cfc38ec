"""The literature's chained laws on the compiled table (nhmm.control.kernel_law).

A bundled law's part controller is a KernelChained: its (ζr, ζ̇r), compiled or not, equal
the per-step Python path's (a ChainedController over the same law object, through the
chart classes) to 1e-12 of their scale, at random states, targets, motions and times: the
chart functions repeat the chart classes' arithmetic (1e-12, tests/test_law_kernels.py)
and the law's lines are the same on both paths, compiled code rounding sin, cos and pow
as the C library does. A re-planning law plans at its first use from the measured start,
the plan the law object itself makes at reset (the same lines: bit for bit).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from nhmm.control.homogeneous import HomogeneousLaw
from nhmm.control.kernel_law import KernelChained, KernelLaw
from nhmm.control.pomet import PometLaw
from nhmm.control.protocol import ChainedController, as_part_controller
from nhmm.control.sampled_steering import SampledSteering
from nhmm.control.samson import SamsonLaw
from nhmm.control.sinusoidal import SinusoidalSteering
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart

RNG = np.random.default_rng(20261218)
LAWS = {
    "samson": SamsonLaw,
    "homogeneous": HomogeneousLaw,
    "pomet": PometLaw,
    "sinusoidal": SinusoidalSteering,
    "sampled_steering": SampledSteering,
}


def _chart(n: int) -> tuple[object, np.ndarray]:
    """A random chart of n states (3: platform, 4: arm) and a q inside it."""
    if n == 3:
        return PlatformChart(tuple(RNG.uniform(-1, 1, 3))), RNG.uniform(-2, 2, 3)
    ratios = GearRatios(*RNG.uniform(0.5, 2.0, 2))
    target = (*RNG.uniform(-1.0, 1.0, 3), RNG.uniform(-2, 2))
    return ArmChart(ratios, target), np.array([*RNG.uniform(-1.0, 1.0, 3), RNG.uniform(-2, 2)])


def _rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


CASES = [(name, n) for name in LAWS for n in (3, 4) if not (name == "pomet" and n == 4)]


@pytest.mark.parametrize("compiled", ["1", "0"])
@pytest.mark.parametrize("name, n", CASES)
def test_kernel_part_is_the_python_path(name, n, compiled, monkeypatch):
    monkeypatch.setenv("NHMM_COMPILED", compiled)
    for _ in range(5):
        chart, q0 = _chart(n)
        kern = LAWS[name](n).part_controller(chart)
        assert isinstance(kern, KernelChained)
        python = ChainedController(chart, LAWS[name](n))
        t0 = float(RNG.uniform(0.0, 3.0))
        for _ in range(4):
            q = q0 + RNG.uniform(-0.1, 0.1, len(q0))
            t = t0 + float(RNG.uniform(0.0, 5.0))
            zeta = RNG.uniform(-0.5, 0.5, 2)
            kern.at_step(t0, q0)
            python.at_step(t0, q0)
            got, want = kern.reference(t, q, zeta), python.reference(t, q, zeta)
            assert _rel(got[0], want[0]) <= 1e-12
            assert _rel(got[1], want[1]) <= 1e-12
            assert kern.time_to_jump(t, q) == pytest.approx(python.time_to_jump(t, q), rel=1e-12)


@pytest.mark.parametrize("name", ["sinusoidal", "sampled_steering"])
def test_a_replanning_law_plans_from_its_first_state(name):
    """The kernel part's first use (a reference or at_step) makes the plan reset makes."""
    chart, q = _chart(4)
    law = LAWS[name](4)
    kern = law.part_controller(chart)
    kern.zeta_ref(0.5, q)
    law.reset(0.5, chart.to_chained(q))
    o = int(kern.p[2])
    np.testing.assert_array_equal(kern.p[o:], law.p[5:])
    assert kern.at_step(0.5, q) and not kern.at_step(0.6, q)  # planned at 0.5, then open


def test_a_user_subclass_keeps_the_python_path():
    """A subclass that redefines u is a user's law: no kernel stands in for its u."""

    class Mine(SamsonLaw):
        def u(self, t, x):
            return 0.0, 0.0

    chart, _ = _chart(3)
    setup = SimpleNamespace(part="platform", chart=chart)  # as_part_controller's two keys
    assert isinstance(as_part_controller(Mine(3), setup), ChainedController)
    assert isinstance(as_part_controller(SamsonLaw(3), setup), KernelChained)
    assert issubclass(SamsonLaw, KernelLaw)
