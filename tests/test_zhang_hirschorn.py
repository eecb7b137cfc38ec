import numpy as np
import pytest

from conftest import central_diff
from nhmm.control.zhang_hirschorn import ZhangHirschorn, tangent_angle
from nhmm.errors import ControllerSetupError, NhmmWarning
from nhmm.geometry import wrap_angle


def test_tangent_angle_is_tangent_to_the_circle(rng):
    """θd at (x, y) is the tangent of x² + (y - r)² = r² through (x, y) and the origin."""
    for _ in range(50):
        x, y = rng.uniform(-3, 3, 2)
        r = (x * x + y * y) / (2 * y)
        normal = np.array([x, y - r])
        tangent = np.array([np.cos(tangent_angle(x, y)), np.sin(tangent_angle(x, y))])
        assert abs(normal @ tangent) < 1e-9 * np.linalg.norm(normal)


def test_gain_condition_refused_or_warned():
    with pytest.raises(ControllerSetupError, match="gain condition"):
        ZhangHirschorn(100.0, 60.0, 0.001, (1.0, 1.0, 1.0))
    with pytest.warns(NhmmWarning, match="gain condition"):
        ZhangHirschorn(100.0, 60.0, 0.001, (1.0, 1.0, 1.0), allow_gain_violation=True)
    ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0))  # the paper's gains pass


def test_law_outside_and_inside_band():
    zh = ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0))
    # at (1, 1) θd = π/2: θ = 1 is below it, rotate positively, do not translate
    assert zh.zeta_ref(0.0, (1.0, 1.0, 1.0)) == (0.0, 100.0)
    v, w = zh.zeta_ref(0.0, (1.0, 1.0, np.pi / 2 + 0.0005))
    assert v == pytest.approx(-40.0 * 2)
    assert w == pytest.approx(-100.0 / 0.001 * 0.0005)
    assert zh.zeta_ref(0.0, (-1.0, 1.0, wrap_angle(tangent_angle(-1.0, 1.0))))[0] > 0


def test_zeta_ref_dot_inside_band(rng):
    zh = ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0))
    for _ in range(20):
        x, y = rng.uniform(0.2, 1.0, 2)
        q = np.array([x, y, tangent_angle(x, y) + rng.uniform(-0.0005, 0.0005)])
        zeta = rng.uniform(-0.01, 0.01, 2)
        qd = np.array([zeta[0] * np.cos(q[2]), zeta[0] * np.sin(q[2]), zeta[1]])
        _, zrd = zh.reference(0.0, q, zeta)
        assert np.allclose(zrd, central_diff(lambda s: zh.zeta_ref(0, q + s * qd), 1e-7), rtol=1e-4)


def test_max_step():
    assert ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0)).max_step() == pytest.approx(1e-5)
