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


@pytest.mark.parametrize("band_gain", [None, 50.0])
def test_zeta_ref_dot_inside_band(band_gain, rng):
    """ζ̇r along the actual motion is the directional derivative of ζr, for the paper's law
    and for a bounded in-band gain (with its θ̇d feed-forward)."""
    zh = ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0), band_gain=band_gain)
    for _ in range(20):
        x, y = rng.uniform(0.2, 1.0, 2)
        q = np.array([x, y, tangent_angle(x, y) + rng.uniform(-0.0005, 0.0005)])
        zeta = rng.uniform(-0.5, 0.5, 2)
        qd = np.array([zeta[0] * np.cos(q[2]), zeta[0] * np.sin(q[2]), zeta[1]])
        _, zrd = zh.reference(0.0, q, zeta)
        assert np.allclose(zrd, central_diff(lambda s: zh.zeta_ref(0, q + s * qd), 1e-7), rtol=1e-4)


def test_max_step():
    assert ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0)).max_step() == pytest.approx(1e-5)


def test_sampled_band_gain_is_the_paper_law_once_the_loop_is_fast():
    """min(k1/ε, 1/(4 h), Km/4): the paper's k1/ε (None) once h <= ε/(4 k1) on the kinematic
    plant (Km = inf); on mujoco at 2 kHz behind Km = 200 it is Km/4 = 50."""
    from nhmm.control.zhang_hirschorn import sampled_band_gain

    inf = float("inf")
    assert sampled_band_gain(100.0, 0.001, 2e-6, inf) is None
    assert sampled_band_gain(100.0, 0.001, 1e-5, inf) == pytest.approx(25000.0)
    assert sampled_band_gain(100.0, 0.001, 5e-4, 200.0) == pytest.approx(50.0)
    with pytest.raises(ControllerSetupError, match="band_gain"):
        ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0), band_gain=2e5)


@pytest.mark.parametrize("kh", [50.0, 2500.0, 1e5])
def test_bounded_band_gain_keeps_the_paper_heading_lag(kh, rng):
    """In the band ω_r − θ̇d = −k_h (e + θ̇d / K), θ̇d = v_r g(q) the tangent's rate along the
    command: the heading error settles at the paper's −θ̇d/K whatever k_h (module doc)."""
    from nhmm.control.zhang_hirschorn import _tangent_rate_per_v

    K = 100.0 / 0.001
    zh = ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0), band_gain=kh)
    for _ in range(20):
        x, y = rng.uniform(0.2, 1.0, 2)
        e = rng.uniform(-0.0009, 0.0009)
        q = (x, y, tangent_angle(x, y) + e)
        v, w = zh.zeta_ref(0.0, q)
        thd = v * _tangent_rate_per_v(*q)
        assert w - thd == pytest.approx(-kh * (e + thd / K), rel=1e-9, abs=1e-12)


def test_time_to_jump_is_when_the_rotation_reaches_the_band(rng):
    """Outside the band v = 0 and θ turns at ±k1 toward θd: the band edge, where v_r jumps,
    is (|e| − ε)/k1 of the law's clock away; inside it no jump is ahead."""
    zh = ZhangHirschorn(100.0, 40.0, 0.001, (1.0, 1.0, 1.0))
    for _ in range(20):
        x, y = rng.uniform(0.2, 1.0, 2)
        th = tangent_angle(x, y) + rng.choice([-1, 1]) * rng.uniform(0.01, 2.0)
        sigma = zh.time_to_jump(0.0, (x, y, th))
        _, w = zh.zeta_ref(0.0, (x, y, th))
        edge = (x, y, th + w * sigma * (1 + 1e-6))  # a hair past the edge
        assert abs(wrap_angle(edge[2] - tangent_angle(x, y))) == pytest.approx(0.001, abs=1e-5)
        assert zh.zeta_ref(0.0, edge)[0] != 0.0  # v_r is on at the edge
    assert zh.time_to_jump(0.0, (1.0, 1.0, np.pi / 2)) == float("inf")
