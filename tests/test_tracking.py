import numpy as np

from conftest import central_diff
from nhmm.control.tracking import CircleTracking
from nhmm.kinematics.unicycle import G1


def test_reference_is_on_the_circle_and_consistent():
    c = CircleTracking((0.0, 5.0), 5.0, 1.0)
    for t in (0.0, 1.3, 7.9):
        x, y, th = c.reference_pose(t)
        assert np.hypot(x, y - 5.0) == np.float64(5.0) or abs(np.hypot(x, y - 5.0) - 5.0) < 1e-12
        vel = central_diff(lambda s, t=t: c.reference_pose(t + s))
        assert np.allclose(vel, [np.cos(th), np.sin(th), 0.2], atol=1e-8)


def test_on_reference_gives_reference_velocities():
    c = CircleTracking((0.0, 5.0), 5.0, 1.0)
    q = c.reference_pose(2.0)
    assert np.allclose(c.zeta_ref(2.0, q), [1.0, 0.2], atol=1e-12)


def test_zeta_ref_dot_matches_finite_differences(rng):
    c = CircleTracking((1.0, 2.0), 3.0, 0.8)
    for _ in range(20):
        q = rng.uniform(-2, 2, 3)
        zeta = rng.uniform(-1, 1, 2)
        t = float(rng.uniform(0, 5))
        qd = G1(q[2]) @ zeta
        _, zrd = c.reference(t, q, zeta)
        fd = central_diff(lambda s, q=q, qd=qd, t=t: c.zeta_ref(t + s, q + s * qd))
        assert np.allclose(zrd, fd, rtol=1e-6, atol=1e-7)
