import numpy as np

from conftest import central_diff
from nhmm.kinematics.chained import chained_rhs
from nhmm.kinematics.unicycle import G1, PlatformChart

TARGETS = [(0.0, 0.0, 0.0), (1.5, -2.0, 0.7)]


def test_chart_round_trip(rng):
    for target in TARGETS:
        chart = PlatformChart(target)
        for _ in range(50):
            q = rng.uniform([-5, -5, -7], [5, 5, 7])
            assert np.allclose(chart.from_chained(chart.to_chained(q)), q, atol=1e-12)
            z = rng.uniform(-5, 5, 3)
            assert np.allclose(chart.to_chained(chart.from_chained(z)), z, atol=1e-12)


def test_target_maps_to_origin():
    for target in TARGETS:
        assert np.allclose(PlatformChart(target).to_chained(target), 0, atol=1e-15)


def test_input_maps_are_inverse(rng):
    chart = PlatformChart(TARGETS[1])
    for _ in range(50):
        q = rng.uniform(-3, 3, 3)
        zeta = rng.uniform(-2, 2, 2)
        w = chart.inputs_from_zeta(q, zeta)
        assert np.allclose(chart.zeta_from_inputs(q, w), zeta, atol=1e-12)


def test_chained_dynamics_by_finite_differences(rng):
    """d/dt z(q(t)) along q̇ = G1(θ)(v, ω) equals the chained rhs with u = u(ζ)."""
    for target in TARGETS:
        chart = PlatformChart(target)
        for _ in range(30):
            q = rng.uniform(-3, 3, 3)
            zeta = rng.uniform(-2, 2, 2)
            qd = G1(q[2]) @ zeta
            assert np.allclose(qd, chart.qdot(q, zeta))
            zdot_fd = central_diff(lambda s: chart.to_chained(q + s * qd))
            z = chart.to_chained(q)
            zdot = chained_rhs(z, chart.inputs_from_zeta(q, zeta))
            assert np.allclose(zdot, zdot_fd, rtol=1e-7, atol=1e-8)


def test_input_map_derivative_by_finite_differences(rng):
    chart = PlatformChart(TARGETS[1])
    for _ in range(30):
        q = rng.uniform(-3, 3, 3)
        zeta = rng.uniform(-2, 2, 2)
        w, wdot = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        qd = chart.qdot(q, zeta)
        fd = central_diff(lambda s: chart.zeta_from_inputs(q + s * np.asarray(qd), w + s * wdot))
        assert np.allclose(chart.zeta_from_inputs_dot(q, qd, w, wdot), fd, rtol=1e-7, atol=1e-8)
