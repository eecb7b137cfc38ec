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
