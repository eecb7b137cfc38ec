import numpy as np
import pytest

from conftest import central_diff
from nhmm.errors import ChartError, ControllerSetupError
from nhmm.kinematics.chained import chained_rhs
from nhmm.kinematics.ncs_arm import (
    G2,
    ArmChart,
    GearRatios,
    chained_from_joint,
    eta_from_nu,
    eta_from_nu_dot,
    joint_from_chained,
    nu_from_eta,
)

RATIOS = [GearRatios(1.0, 1.0), GearRatios(0.6, 1.7)]
LIMIT = 1.3  # rad, inside (-pi/2, pi/2) with margin for well-conditioned checks


def random_q(rng):
    return np.array([*rng.uniform(-LIMIT, LIMIT, 2), *rng.uniform(-3, 3, 2)])


def test_round_trip(rng):
    for r in RATIOS:
        for _ in range(50):
            q = random_q(rng)
            assert np.allclose(joint_from_chained(chained_from_joint(q, r), r), q, atol=1e-12)


def test_chained_dynamics_by_finite_differences(rng):
    """ż (finite differences along eq. 8) equals the chained rhs with ν = ν(η): checks ν2."""
    for r in RATIOS:
        for _ in range(40):
            q = random_q(rng)
            eta = rng.uniform(-2, 2, 2)
            qd = G2(q, r) @ eta
            fd = central_diff(lambda s: chained_from_joint(q + s * qd, r))
            z = chained_from_joint(q, r)
            assert np.allclose(chained_rhs(z, nu_from_eta(q, eta, r)), fd, rtol=1e-6, atol=1e-7)


def test_paper_nu2_formula(rng):
    """The printed ν2 (paper, after eq. 9) is what we use: compare with a direct transcription."""
    for r in RATIOS:
        q = random_q(rng)
        e1, e2 = rng.uniform(-2, 2, 2)
        c1, s1, c2, s2 = np.cos(q[0]), np.sin(q[0]), np.cos(q[1]), np.sin(q[1])
        printed = r.a2 * r.a3 * (e1 / (c1**2 * c2**3) + 3 * r.a2 * s1**2 * s2 * e2 / (c1 * c2**4))
        assert nu_from_eta(q, (e1, e2), r)[1] == pytest.approx(printed, rel=1e-14)


def test_input_maps_inverse_and_derivative(rng):
    for r in RATIOS:
        for _ in range(30):
            q = random_q(rng)
            eta = rng.uniform(-2, 2, 2)
            nu = nu_from_eta(q, eta, r)
            assert np.allclose(eta_from_nu(q, nu, r), eta, atol=1e-10)
            nudot = rng.uniform(-1, 1, 2)
            qd = G2(q, r) @ eta
            fd = central_diff(lambda s: eta_from_nu(q + s * qd, np.add(nu, s * nudot), r))
            assert np.allclose(eta_from_nu_dot(q, qd, nu, nudot, r), fd, rtol=1e-6, atol=1e-7)


def test_shifted_chart_keeps_chained_form(rng):
    r = RATIOS[1]
    chart = ArmChart(r, (0.17, 0.17, 0.17, 2.0))
    assert np.allclose(chart.to_chained(chart.target), 0, atol=1e-15)
    for _ in range(30):
        q = random_q(rng)
        eta = rng.uniform(-2, 2, 2)
        qd = np.asarray(chart.qdot(q, eta))
        fd = central_diff(lambda s: chart.to_chained(q + s * qd))
        x = chart.to_chained(q)
        assert np.allclose(chained_rhs(x, chart.inputs_from_zeta(q, eta)), fd, rtol=1e-6, atol=1e-7)
        assert np.allclose(chart.from_chained(x), q, atol=1e-11)


@pytest.mark.parametrize("bad", [np.pi / 2, -np.pi / 2, 2.0, -1.6])
def test_outside_chart_raises(bad):
    r = RATIOS[0]
    for q in ([bad, 0.1, 0, 0], [0.1, bad, 0, 0]):
        with pytest.raises(ChartError, match=r"outside the arm's chained-form chart"):
            chained_from_joint(q, r)
        with pytest.raises(ChartError):
            eta_from_nu(q, (0.1, 0.1), r)


def test_gear_ratios_validated():
    with pytest.raises(ControllerSetupError, match="a2"):
        GearRatios(0.0, 1.0)
    with pytest.raises(ControllerSetupError, match="a3"):
        GearRatios(1.0, float("nan"))
