import numpy as np
import pytest

from conftest import base_scenario, central_diff
from nhmm.control.astolfi import (
    Astolfi,
    AstolfiLaw,
    astolfi_du,
    default_deadband,
    lambda_matrix,
    place_poles,
)
from nhmm.errors import ControllerSetupError
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart
from nhmm.run import simulate
from nhmm.scenario import parse_scenario
from nhmm.state import Q


@pytest.mark.parametrize("n", [3, 4, 5, 6])
@pytest.mark.parametrize("k", [0.3, 1.0, 2.5])
def test_spectrum_equals_requested(n, k):
    rng = np.random.default_rng(n * 10 + int(k * 10))
    reqs = [None, -rng.uniform(0.5, 4, n - 1)]
    if n >= 3:
        pair = [complex(-1.5, 0.8), complex(-1.5, -0.8)]
        reqs.append(np.array(pair + [-2.0] * (n - 3)))
    for req in reqs:
        p = place_poles(n, k, req)
        eig = np.linalg.eigvals(lambda_matrix(k, p))
        want = np.full(n - 1, -2.0) if req is None else np.asarray(req)
        # compare the characteristic polynomials: well-conditioned even for repeated roots
        assert np.allclose(np.poly(eig), np.poly(want), rtol=1e-9, atol=1e-9)


def test_platform_gains_closed_form():
    # n = 3: char. poly λ² - (p2 + k) λ + k (p2 + p3) = (λ + 2)²  =>  p2 = -4 - k, p3 = 4/k + 4 + k
    for k in (0.5, 1.0, 3.0):
        p = place_poles(3, k)
        assert p == pytest.approx([-4 - k, 4 / k + 4 + k], rel=1e-12)


def test_refuses_bad_setup():
    with pytest.raises(ControllerSetupError, match="k = "):
        place_poles(3, 0.0)
    with pytest.raises(ControllerSetupError, match="negative real part"):
        place_poles(3, 1.0, [-1.0, 0.5])
    with pytest.raises(ControllerSetupError, match="need 3 values"):
        place_poles(4, 1.0, [-1.0, -2.0])
    with pytest.raises(ControllerSetupError, match="pairs"):
        place_poles(3, 1.0, [complex(-1, 1), -2.0])


def test_zero_at_x1_zero():
    law = AstolfiLaw.from_poles(4, 1.0)
    assert law.inputs([0.0, 0.3, -0.2, 0.1]) == (0.0, 0.0)
    # the compiled step's rate is 0 on the band too
    ctrl = Astolfi(ArmChart(GearRatios(0.9, 1.1), (0.0, 0.0, 0.0, 0.0)), law)
    x, xd = np.array([0.0, 0.3, -0.2, 0.1]), np.ones(4)
    assert astolfi_du(ctrl.p, 0.0, x, xd) == (0.0, 0.0)


def test_x1_decays_exponentially():
    """Under Astolfi on the kinematic plant x1(t) = x1(0) e^(-k t) (platform: x1 = θ).

    RK4 with h = 1e-3 on ẋ1 = -k x1 has relative error ≈ t k⁵ h⁴ / 120 ≈ 1e-13 here;
    we allow 1e-9 relative.
    """
    k = 1.0
    sc = parse_scenario(base_scenario(duration=8.0))
    res = simulate(sc, progress=False)
    x1 = res.q[:, Q.THETA]
    assert np.allclose(x1, 1.0 * np.exp(-k * res.t), rtol=1e-9, atol=0)


def _zeta_dot_fd(ctrl, q, zeta):
    qd = np.asarray(ctrl.chart.qdot(q, zeta))
    return central_diff(lambda s: ctrl.zeta_ref(s, q + s * qd))


def test_zeta_ref_dot_matches_finite_differences(rng):
    ctrls = [
        Astolfi(PlatformChart((0.2, -0.1, 0.3)), AstolfiLaw.from_poles(3, 1.0)),
        Astolfi(
            ArmChart(GearRatios(1.0, 1.0), (0.17, 0.17, 0.17, 2.0)), AstolfiLaw.from_poles(4, 1.0)
        ),
    ]
    for ctrl in ctrls:
        for _ in range(20):
            n = ctrl.chart.n
            q = rng.uniform(-0.8, 0.8, n)  # the part configuration has n entries for both parts
            zeta = rng.uniform(-1, 1, 2)
            zr, zrd = ctrl.reference(0.0, q, zeta)
            assert np.allclose(zrd, _zeta_dot_fd(ctrl, q, zeta), rtol=1e-5, atol=1e-6)
            # along its own reference (the kinematic plant)
            _, zrd_own = ctrl.reference(0.0, q)
            assert np.allclose(zrd_own, _zeta_dot_fd(ctrl, q, zr), rtol=1e-5, atol=1e-6)


def test_default_deadband_bounds_rounding_noise():
    """Outside the band, an absolute error eps in x_n changes ξ_n = x_n / x1^(n-2) by <= 1e-6."""
    eps = np.finfo(float).eps
    for n in (3, 4, 5):
        d = default_deadband(n)
        assert eps / d ** (n - 2) == pytest.approx(1e-6, rel=1e-9)


def _astolfi_run(part: str, k: float, **controller):
    """Astolfi with gain k and the bundled spectrum (−2) on the kinematic plant, 20 s
    (20/k s for k < 1): the platform from the 7.2 start, the arm with φ* − φ0 = 1 rad."""
    from nhmm.metrics import summarize
    from nhmm.run import simulate
    from nhmm.scenario import parse_scenario

    ctrl = {"kind": "astolfi", "k": k, **controller}
    data = base_scenario(duration=20.0 / min(k, 1.0), integration={"dt": 1e-3, "log_dt": 0.01})
    if part == "arm":
        del data["platform"]
        data["arm"] = {
            "start_deg": [-10.0, -10.0, -10.0],
            "target_deg": [10.0, 10.0, 10.0],
            "phi_target": 1.0,
            "controller": ctrl,
        }
    else:
        data["platform"]["controller"] = ctrl
    return summarize(simulate(parse_scenario(data), progress=False))


@pytest.mark.parametrize("k", [0.25, 0.5, 1.0, 2.0, 4.0])
def test_astolfi_reaches_the_target_for_every_gain(k):
    """The exact closed loop converges for any k > 0; with the band and the restarts the
    law gets there too: the platform within 1e-8 m, the arm within 1e-5 rad (its floor is
    0.18 δ ≈ 3-6e-6 rad, see nhmm.control.astolfi)."""
    plat = _astolfi_run("platform", k)
    assert plat["errors"]["platform_position_m"] <= 1e-8
    assert plat["reached"]["platform"]["reached"]
    arm = _astolfi_run("arm", k)
    assert arm["errors"]["arm_max_joint_rad"] <= 1e-5
    assert arm["status"] == "ok"


def test_without_restarts_a_fast_gain_stops_short_and_says_so():
    """restarts = 0 is the paper's law: with k = 4 against Λ at −2 the arm freezes in the
    band before ξ has converged (the defect the restarts cure), and the summary says so."""
    arm = _astolfi_run("arm", 4.0, restarts=0)
    assert arm["errors"]["arm_max_joint_rad"] > 1e-2
    assert not arm["reached"]["arm"]["reached"]
    assert arm["status"].startswith("target not reached: arm_max_joint_rad")


def test_astolfi_from_x1_zero_moves_out_and_reaches_the_target():
    """x1(0) = 0 (heading already at the target): the law alone gives u = 0 for ever; the
    restart moves x1 out first, as the theorem prescribes."""
    from nhmm.metrics import summarize
    from nhmm.run import simulate
    from nhmm.scenario import parse_scenario

    data = base_scenario(duration=25.0, integration={"dt": 1e-3, "log_dt": 0.01})
    data["platform"]["start"] = [1.0, 0.5, 0.0]
    s = summarize(simulate(parse_scenario(data), progress=False))
    assert s["errors"]["platform_position_m"] <= 1e-8
