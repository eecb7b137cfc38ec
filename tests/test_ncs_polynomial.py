import numpy as np
import pytest

from nhmm.control.ncs_polynomial import NCSPolynomial, chained_polynomials, steering_matrices
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.chained import chained_rhs
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart


def paper_matrices(b0, T):
    """Eq. 19 as printed, with N[2,1] corrected from b0²T to b0 T (see module doc)."""
    M = np.array(
        [
            [T, T**2 / 2, T**3 / 3],
            [b0 * T**2 / 2, b0 * T**3 / 6, b0 * T**4 / 12],
            [b0**2 * T**3 / 6, b0**2 * T**4 / 24, b0**2 * T**5 / 60],
        ]
    )
    N = np.array([[1, 0, 0], [b0 * T, 1, 0], [b0**2 * T**2 / 2, b0 * T, 1]])
    return M, N


@pytest.mark.parametrize(("b0", "T"), [(0.2, 10.0), (-0.7, 3.0), (1.3, 1.0)])
def test_matrices_match_paper(b0, T):
    M, N = steering_matrices(4, b0, T)
    Mp, Np = paper_matrices(b0, T)
    assert np.allclose(M, Mp, rtol=1e-13)
    assert np.allclose(N, Np, rtol=1e-13)


def test_printed_N_entry_is_a_typo():
    """z4(T) under w1 = b0, w2 = 0 from z3(0) = 1: exactly b0 T (the paper prints b0² T)."""
    b0, T = 0.3, 10.0
    polys = chained_polynomials([0.0, 0.0, 1.0, 0.0], b0, [0.0, 0.0, 0.0])
    assert polys[3](T) == pytest.approx(b0 * T)
    assert polys[3](T) != pytest.approx(b0**2 * T)


def test_polynomials_solve_the_chained_system(rng):
    x0 = rng.uniform(-1, 1, 5)
    b0, c = 0.4, rng.uniform(-1, 1, 4)
    polys = chained_polynomials(x0, b0, c)
    for t in (0.3, 1.7):
        x = [p(t) for p in polys]
        xdot = [p.deriv()(t) for p in polys]
        w2 = sum(cj * t**j for j, cj in enumerate(c))
        assert np.allclose(xdot, chained_rhs(x, (b0, w2)), rtol=1e-12)


@pytest.mark.parametrize("n_chart", ["arm", "platform"])
def test_plan_reaches_target_exactly(n_chart):
    if n_chart == "arm":
        chart = ArmChart(GearRatios(1.0, 1.0), (*np.radians([10, 10, 10]), 2.0))
        q0 = (*np.radians([-10, -10, -10]), 0.0)
    else:
        chart = PlatformChart((0.0, 0.0, 0.0))
        q0 = (1.0, 1.0, 1.0)
    plan = NCSPolynomial(chart, q0, 10.0)
    assert np.allclose(plan.nominal_chained(10.0), 0, atol=1e-12)
    assert np.allclose(plan.nominal_q(0.0), q0, atol=1e-12)


def test_refuses_singular_M():
    chart = ArmChart(GearRatios(1.0, 1.0), (0.1, 0.1, 0.1, 0.0))
    with pytest.raises(ControllerSetupError, match="singular"):
        NCSPolynomial(chart, (-0.1, -0.1, -0.1, 0.0), 10.0)
    with pytest.raises(ControllerSetupError, match="T = "):
        NCSPolynomial(chart, (-0.1, -0.1, -0.1, 1.0), 0.0)


def _arm_plan(timing):
    chart = ArmChart(GearRatios(1.0, 1.0), (*np.radians([10, 10, 10]), 2.0))
    return NCSPolynomial(chart, (*np.radians([-10, -10, -10]), 0.0), 10.0, timing)


@pytest.mark.parametrize("t", [0.7, 3.1, 5.0, 9.2])
def test_smooth_timing_solves_the_chained_system(t):
    """On the quintic clock x(t) = x̃(s(t)) still solves ẋ = f(x, w(t)) (central differences,
    h = 1e-6: error O(h²) ≈ 1e-12 relative), and ẇ is the derivative of w."""
    plan = _arm_plan("smooth")
    h = 1e-6
    xdot = (np.array(plan.nominal_chained(t + h)) - plan.nominal_chained(t - h)) / (2 * h)
    w, wdot = plan.inputs(t)
    assert np.allclose(xdot, chained_rhs(plan.nominal_chained(t), w), rtol=1e-7, atol=1e-9)
    wfd = (np.array(plan.inputs(t + h)[0]) - plan.inputs(t - h)[0]) / (2 * h)
    assert np.allclose(wfd, wdot, rtol=1e-7, atol=1e-9)


def test_smooth_timing_same_path_at_rest_at_both_ends():
    """The smooth plan passes through the constant plan's states (x(t) = x̃(s(t))), ends on
    the target, and its inputs vanish at t = 0 and as t → T (σ'(τ) = 30 τ² (1 − τ)²)."""
    const, smooth = _arm_plan("constant"), _arm_plan("smooth")
    for t in (2.0, 5.0, 8.0):
        s = smooth.clock(t)[0]
        assert np.allclose(smooth.nominal_chained(t), const.nominal_chained(s), atol=1e-14)
    assert np.allclose(smooth.nominal_chained(10.0), 0.0, atol=1e-12)
    assert smooth.inputs(0.0)[0] == (0.0, 0.0)
    w_end = np.abs(smooth.inputs(10.0 - 1e-4)[0])
    w_peak = np.abs(const.inputs(10.0 - 1e-4)[0])
    # σ'(1 − 1e-5) ≤ 30 (1e-5)² = 3e-9; w̃ at s(T − 1e-4) and at T − 1e-4 differ by < 1 %
    assert np.all(w_end <= 1.01 * 3e-9 * w_peak)


def test_unknown_timing_refused():
    with pytest.raises(ControllerSetupError, match="timing"):
        _arm_plan("fast")
