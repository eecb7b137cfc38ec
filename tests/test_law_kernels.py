"""The compiled laws' shared arithmetic (nhmm.control.law_kernels, nhmm.kinematics.chart_kernels).

The chart functions repeat the chart classes' scalar arithmetic: they agree to 1e-12 of
the values' scale (rounding of a few operations in another order, e.g. x**3 as x*x*x)
at random states and targets. A law's ζ̇r is the rate of its ζr along q̇ = G(q) ζ: it
agrees with a central difference of ζr along the motion to the difference's own error
(O(τ²) with τ = 1e-5 and the ζr's curvature ≲ 1e2 here: 1e-6 relative, with rounding
ε|ζr|/τ ≈ 1e-11 well below).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nhmm.control.astolfi import Astolfi, AstolfiLaw
from nhmm.kinematics import chart_kernels as ck
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart

RNG = np.random.default_rng(20261217)


def _charts(n: int) -> list[tuple[object, np.ndarray]]:
    """n random (chart, q) pairs of each part, q inside the arm's chart."""
    out: list[tuple[object, np.ndarray]] = []
    for _ in range(n):
        tgt = RNG.uniform(-1.0, 1.0, 3)
        out.append((PlatformChart(tuple(tgt)), RNG.uniform(-2.0, 2.0, 3)))
        ratios = GearRatios(*RNG.uniform(0.5, 2.0, 2))
        arm_t = (*RNG.uniform(-1.2, 1.2, 3), RNG.uniform(-2, 2))
        q = np.array([*RNG.uniform(-1.2, 1.2, 3), RNG.uniform(-2, 2)])
        out.append((ArmChart(ratios, arm_t), q))
    return out


def _rel(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


@pytest.mark.parametrize("chart, q", _charts(20))
def test_chart_functions_match_the_chart_classes(chart, q):
    p = ck.chart_head(chart)
    x = np.empty(chart.n)
    assert ck.to_chained(p, q, x)
    assert _rel(x, chart.to_chained(q)) <= 1e-12
    zeta = RNG.uniform(-1.0, 1.0, 2)
    assert _rel(ck.inputs_from_zeta(p, q, x, zeta), chart.inputs_from_zeta(q, zeta)) <= 1e-12
    w = RNG.uniform(-1.0, 1.0, 2)
    assert _rel(ck.zeta_from_inputs(p, q, x, *w), chart.zeta_from_inputs(q, w)) <= 1e-12
    qd = np.empty(len(q))
    ck.qdot(p, q, *zeta, qd)
    assert _rel(qd, chart.qdot(q, zeta)) <= 1e-12
    wd = tuple(RNG.uniform(-1.0, 1.0, 2))
    got = ck.zeta_from_inputs_dot(p, q, x, qd, tuple(w), wd)
    assert _rel(got, chart.zeta_from_inputs_dot(q, qd, w, wd)) <= 1e-12


def test_off_the_arm_chart_is_said():
    chart = ArmChart(GearRatios(1.0, 1.0), (0.0, 0.0, 0.0, 0.0))
    x = np.empty(4)
    assert not ck.to_chained(ck.chart_head(chart), np.array([math.pi / 2, 0, 0, 0]), x)


@pytest.mark.parametrize("compiled", ["1", "0"])
@pytest.mark.parametrize("chart, q", _charts(6))
def test_astolfi_rate_is_the_derivative_of_its_reference(chart, q, compiled, monkeypatch):
    monkeypatch.setenv("NHMM_COMPILED", compiled)
    ctrl = Astolfi(chart, AstolfiLaw.from_poles(chart.n, 1.0))
    zeta = RNG.uniform(-0.5, 0.5, 2)
    zr, zrd = ctrl.reference(0.0, q, zeta)
    qd = np.array(chart.qdot(q, zeta))
    tau = 1e-5
    plus = np.array(ctrl.zeta_ref(0.0, q + tau * qd))
    minus = np.array(ctrl.zeta_ref(0.0, q - tau * qd))
    fd = (plus - minus) / (2 * tau)
    assert np.max(np.abs(np.array(zrd) - fd)) <= 1e-6 * max(1.0, np.max(np.abs(fd)))
    # ζr itself: the chained law through the chart classes
    w = ctrl.law.inputs(chart.to_chained(q))
    assert _rel(zr, chart.zeta_from_inputs(q, w)) <= 1e-12
