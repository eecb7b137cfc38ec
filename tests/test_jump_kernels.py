"""Every bundled law's jump prediction σ (``time_to_jump``) is the law table's
(:func:`nhmm.control.law_kernels.law_time_to_jump`, :func:`~.law_kernels.part_time_to_jump`).

1. The Python method is the table's function run as Python, so on the reference path the
   two are equal to the bit. Compiled, the functions of the open-loop laws (sinusoidal,
   sampled steering) are sums, differences and products of doubles, which numba (no
   fastmath) rounds as Python does: equal to the bit too. Zhang–Hirschorn's σ also calls
   atan and a float modulo, which libm and LLVM may round differently by an ulp each:
   |Δe| ≤ 8 ulp(π) (θd = 2 atan, e = wrap(θ − θd)), so |Δσ| ≤ 8 ulp(π)/k1.
   ``law_time_to_jump`` receives the chained x, from which the pose comes back through a
   rotation and its inverse: |Δ(x, y)| ≤ 8 ε r, and θd = 2 atan(y/x) has gradient 2/r,
   so |Δe| ≤ 32 ε (+ the wrap's ulp): ``ZH_CHAINED`` = 64 ε rad on e, divided by k1 on σ.
2. Along a kinematic run, ζr is continuous on [t, t + σ − 2h] and jumps within one
   sample h (the law's check is at the first step at or after the edge) of t + σ.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.compiled import load
from nhmm.control import law_kernels as lk
from nhmm.control import law_numbers
from nhmm.control.homogeneous import HomogeneousLaw
from nhmm.control.kernel_law import KernelChained, KernelLaw
from nhmm.control.pomet import PometLaw
from nhmm.control.sampled_steering import SampledSteering
from nhmm.control.samson import SamsonLaw
from nhmm.control.sinusoidal import SinusoidalConfig, SinusoidalSteering
from nhmm.control.zhang_hirschorn import ZhangHirschorn, tangent_angle
from nhmm.controllers import build_controller
from nhmm.geometry import wrap_angle
from nhmm.kinematics.unicycle import PlatformChart
from nhmm.plants import make_plant
from nhmm.run import simulate
from nhmm.scenario import load_scenario

RNG = np.random.default_rng(20261217)
EPS = np.finfo(float).eps
ULP_PI = math.ulp(math.pi)
ZH_CHAINED = 64 * EPS  # rad on e (module doc)


@pytest.fixture(scope="module")
def compiled():
    """The table's two σ entries compiled (numba), or a skip where numba cannot load."""
    if load("nhmm.control.kernels", True) is None:
        pytest.skip("numba cannot compile here")
    import numba

    return numba.njit(lk.law_time_to_jump), numba.njit(lk.part_time_to_jump)


def _zh(rng: np.random.Generator) -> ZhangHirschorn:
    target = tuple(rng.uniform(-1.0, 1.0, 3))
    k1, eps = float(rng.uniform(0.5, 200.0)), float(rng.uniform(1e-4, 0.3))
    return ZhangHirschorn(k1, 1e-3, eps, start=target, target=target)  # type: ignore[arg-type]


def _zh_pose(zh: ZhangHirschorn, rng: np.random.Generator) -> np.ndarray:
    """A pose inside, near, or outside ZH's band (heading error e drawn around ±ε)."""
    xt, yt, tht = zh.target
    r, phi = rng.uniform(0.01, 3.0), rng.uniform(-math.pi, math.pi)
    xr, yr = r * math.cos(phi), r * math.sin(phi)
    e = rng.choice([rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0) * zh.epsilon])
    th = tangent_angle(xr, yr) + e + tht
    c, s = math.cos(tht), math.sin(tht)
    return np.array([xt + c * xr - s * yr, yt + s * xr + c * yr, th])


def _band_error(zh: ZhangHirschorn, q: np.ndarray) -> float:
    x, y, th = zh.relative_pose(q)
    return abs(wrap_angle(th - tangent_angle(x, y)))


def test_zhang_hirschorn_sigma_is_the_tables(compiled):
    law_c, part_c = compiled
    kind = law_numbers.ZHANG_HIRSCHORN
    inside = outside = 0
    for _ in range(400):
        zh = _zh(RNG)
        q, t = _zh_pose(zh, RNG), float(RNG.uniform(0.0, 10.0))
        want = zh.time_to_jump(t, q)
        e = _band_error(zh, q)
        assert math.isinf(want) == (e <= zh.epsilon)
        if math.isinf(want):
            inside += 1
        else:
            outside += 1
            assert want == pytest.approx((e - zh.epsilon) / zh.k1, abs=1e-15, rel=1e-15)
        assert lk.part_time_to_jump(kind, zh.p, t, q) == want  # the same function
        got = part_c(kind, zh.p, t, q)
        if abs(e - zh.epsilon) <= 8 * ULP_PI:  # an ulp could move it across the edge
            continue
        assert got == want or abs(got - want) <= 8 * ULP_PI / zh.k1
        x = np.array(PlatformChart(zh.target).to_chained(q), dtype=float)
        if abs(e - zh.epsilon) <= ZH_CHAINED:
            continue
        for fn in (lk.law_time_to_jump, law_c):
            got = fn(kind, zh.p, t, x)
            assert got == want or abs(got - want) <= ZH_CHAINED / zh.k1
    assert inside > 50 and outside > 50  # both sides of the band were drawn


def _open_loop(name: str, n: int) -> KernelLaw:
    if name == "sinusoidal":
        cfg = SinusoidalConfig(duration=float(RNG.uniform(1.0, 20.0)), amplitude=1.0)
        return SinusoidalSteering(n, cfg)
    return SampledSteering(n)


@pytest.mark.parametrize("n", [3, 4])
@pytest.mark.parametrize("name", ["sinusoidal", "sampled_steering"])
def test_open_loop_sigma_is_the_tables_to_the_bit(name, n, compiled):
    """At random times and on the edges (stage edges, updates) exactly and one ulp off."""
    law_c, part_c = compiled
    chart = PlatformChart((0.0, 0.0, 0.0)) if n == 3 else None
    for _ in range(4):
        law = _open_loop(name, n)
        t0 = float(RNG.uniform(-2.0, 2.0))
        law.reset(t0, RNG.uniform(-1.0, 1.0, n))
        period = law.p[int(law.p[2])]  # the duration, or sampled steering's T
        edges = [t0 + j * period / (n - 1) for j in range(n + 1)]
        times = [*RNG.uniform(t0 - 1.0, t0 + 1.5 * period, 40)]
        times += [v for e in edges for v in (e, math.nextafter(e, -1e9), math.nextafter(e, 1e9))]
        for t in sorted(times):
            if name == "sampled_steering" and t >= law.next_update:
                law.at_step(t, RNG.uniform(-1.0, 1.0, n))  # across update instants
            x = RNG.uniform(-1.0, 1.0, n)
            want = law.time_to_jump(t, x)
            assert want >= 0.0
            assert lk.law_time_to_jump(law.kernel_kind, law.p, t, x) == want
            assert law_c(law.kernel_kind, law.p, t, x) == want
        if chart is not None:  # the part controller: its own p, the same σ
            part = KernelChained(chart, _open_loop(name, n))
            q = RNG.uniform(-1.0, 1.0, 3)
            part.at_step(t0, q)
            for t in RNG.uniform(t0, t0 + period, 10):
                want = part.time_to_jump(float(t), q)
                assert part_c(part.kernel_kind, part.p, float(t), q) == want


@pytest.mark.parametrize("law", [SamsonLaw(3), PometLaw(3), HomogeneousLaw(3)])
def test_laws_without_jumps_are_inf_in_the_table(law, compiled):
    part = KernelChained(PlatformChart((0.0, 0.0, 0.0)), law)
    assert part.kernel_time_to_jump is True
    q = RNG.uniform(-1.0, 1.0, 3)
    assert math.isinf(part.time_to_jump(0.3, q))
    assert math.isinf(compiled[1](part.kernel_kind, part.p, 0.3, q))


def test_a_law_predicting_in_python_is_flagged():
    class Mine(SinusoidalSteering):
        def kernel_time_to_jump(self, p, t, x):
            return 1.0

    chart = PlatformChart((0.0, 0.0, 0.0))
    assert KernelChained(chart, SinusoidalSteering(3)).kernel_time_to_jump is True
    assert KernelChained(chart, Mine(3)).kernel_time_to_jump is False
    assert ZhangHirschorn.kernel_time_to_jump is True


def _jumps(res, h: float) -> np.ndarray:
    """Whether ζr jumps between logged samples i and i+1: some |Δζr_j| beyond 4 h max|ζ̇r_j|
    of the two samples (twice the smooth change's bound, doubled again for the rate's own
    change within h) and 1e-9 (rounding of ζr ~ 1e2).
    """
    dz = np.abs(np.diff(res.zeta_ref, axis=0))
    rate = np.abs(res.zeta_ref_dot)
    bound = 4 * h * np.maximum(rate[1:], rate[:-1]) + 1e-9
    return np.any(dz > bound, axis=1)


def _check_sigma(res, sigma_at, points, h) -> int:
    """ζr has no jump in (t, t + σ − 2h] and one in [t + σ − 2h, t + σ + 2h]; returns the
    count of finite σ checked.
    """
    jumps = _jumps(res, h)
    finite = 0
    for t in points:
        i = round(t / h)
        sigma = sigma_at(res.t[i], res.q[i])
        end = res.t[-1] if math.isinf(sigma) else res.t[i] + sigma
        quiet = (res.t[:-1] >= res.t[i]) & (res.t[1:] <= end - 2 * h)
        assert not np.any(jumps[quiet]), (t, sigma)
        if math.isfinite(sigma) and end + 2 * h <= res.t[-1]:
            finite += 1
            near = (res.t[1:] >= end - 2 * h) & (res.t[:-1] <= end + 2 * h)
            assert np.any(jumps[near]), (t, sigma)
    return finite


def test_zhang_hirschorn_jumps_when_sigma_says():
    sc = load_scenario(SCENARIOS / "paper_7_2_platform_zhang_hirschorn.toml")
    h = sc.integration.dt
    res = simulate(sc.with_overrides({"integration.log_dt": h}), duration=0.01, progress=False)
    assert res.completed
    c = sc.platform.controller
    zh = ZhangHirschorn(c.k1, c.k2, c.epsilon, sc.platform.start, sc.platform.target)
    assert _check_sigma(res, zh.time_to_jump, [0.0, 0.002, 0.004], h) == 3


class Recorded(KernelChained):
    """A part that keeps a copy of its array after each plan (the plan in force from then)."""

    def plan(self, t: float, q: np.ndarray) -> None:
        super().plan(t, q)
        self.__dict__.setdefault("plans", []).append((t, self.p.copy()))

    def sigma_at(self, t: float, q: np.ndarray) -> float:
        """σ at (t, q) of the plan in force at t."""
        p = [p for at, p in self.__dict__["plans"] if at <= t][-1]
        return self.law.kernel_time_to_jump(p, t, self._x(q))


@pytest.mark.parametrize("name", ["sampled_steering", "sinusoidal"])
def test_open_loop_laws_jump_when_sigma_says(name):
    """Stage edges 3 s (sampled steering, T = 6 s) or 6 s (sinusoidal, 12 s) apart, and
    sampled steering's updates every 6 s: points before each.
    """
    sc = load_scenario(SCENARIOS / f"lit_7_2_platform_{name}.toml")
    h = sc.integration.dt
    kind = SampledSteering if name == "sampled_steering" else SinusoidalSteering
    part = Recorded(PlatformChart(tuple(sc.platform.target)), kind(3, sc.platform.controller))
    res = simulate(sc, duration=13.0, progress=False, platform_law=part)
    assert res.completed
    points = [0.3, 2.9, 4.5, 5.2, 6.1, 7.3, 9.5, 10.0]
    assert _check_sigma(res, part.sigma_at, points, h) == len(points)


def test_zhang_hirschorn_cruises_natively_to_the_bit(monkeypatch):
    """The governed ZH run on mujoco cruises in compiled code now (its σ in the table): the
    native loop and the per-step path give the same bits, across the band entry (σ finite
    before it, the brake's steps handed to the Python governor)."""
    from nhmm.plants.mujoco.native import capi
    from nhmm.plants.mujoco.native.group import NativeGroup
    from nhmm.plants.mujoco.native.steps import NativeSteps

    if capi.layout() is None:
        pytest.skip(f"no native path here: {capi.WHY_NOT}")
    monkeypatch.setattr(NativeGroup, "rate_choice", False)  # hand-backs: the same Python
    sc = load_scenario(SCENARIOS / "paper_7_2_platform_zhang_hirschorn.toml")
    assert make_plant("mujoco", sc).why_not_native(build_controller(sc, "mujoco")) is None
    native = simulate(sc, plant="mujoco", duration=0.3, progress=False)
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    per_step = simulate(sc, plant="mujoco", duration=0.3, progress=False)
    assert native.completed and native.steps == per_step.steps
    assert np.any(native.zeta_ref[:, 0] != 0.0)  # v_r ≠ 0: the band was entered
    assert native.governor is not None and native.governor[:, 0].min() < 1.0  # braked
    for field in ("q", "zeta", "zeta_ref", "zeta_ref_dot", "torque", "governor"):
        np.testing.assert_array_equal(getattr(native, field), getattr(per_step, field), field)
