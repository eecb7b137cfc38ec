"""The study rows' path lengths (nhmm.study.jobs.path_lengths) against closed forms, and
the leaderboard's path column."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pyarrow.parquet as pq

from nhmm.state import Q
from nhmm.study import leaderboard
from nhmm.study.execute import execute
from nhmm.study.jobs import path_lengths
from nhmm.study.spec import load_study

DURATION = 2.0
RADIUS = 5.0


def test_platform_on_its_circle_travels_speed_times_time(tmp_path: Path):
    """On the kinematic plant the platform starts on its circle and tracks it exactly, so it
    travels speed × duration; the log's polygon of chords is shorter by (Δs)²/(24 R²)
    relative (Δs = speed × log_dt ≤ 2 mm: < 1e-8), the plant's integration adds round-off:
    1e-6 relative is a bound with two orders to spare. The arm's joint-space length is at
    least the straight distance between its first and last joints (triangle inequality).
    """
    p = tmp_path / "s.toml"
    p.write_text(
        'version = 1\nname = "paths"\nbase = "feedback_7_1_arm"\nplants = ["kinematic"]\n'
        f"samples = 3\nseed = 11\nduration = {DURATION}\n"
        '[laws.open]\n"arm.controller" = { kind = "ncs_polynomial", T = 1.5 }\n'
        f'"platform.controller" = {{ kind = "circle", center = [0.0, {RADIUS}], '
        f"radius = {RADIUS}, speed = 1.0 }}\n"
        '[vary."platform.controller.speed"]\nuniform = [0.5, 2.0]\n'
    )
    plan = load_study(p)
    execute(plan, tmp_path / "out", workers=1, progress=False)
    rows = pq.read_table(tmp_path / "out" / "results.parquet").to_pylist()
    assert len(rows) == 3
    speeds = set()
    for row in rows:
        speed = float(row["param.platform.controller.speed"])
        speeds.add(speed)
        assert math.isclose(row["path.platform_xy_m"], speed * DURATION, rel_tol=1e-6)
        final = [row[f"summary.final.theta{i}"] for i in (1, 2, 3)]
        start = np.radians(plan.scenarios["open"].arm.start_deg)
        assert row["path.arm_joint_rad"] >= float(np.linalg.norm(np.subtract(final, start)))
    assert len(speeds) == 3  # three different circles' speeds, each its own length


def _res(q: np.ndarray, platform: bool = True, arm: bool = True) -> SimpleNamespace:
    sc = SimpleNamespace(platform=object() if platform else None, arm=object() if arm else None)
    return SimpleNamespace(q=q, scenario=sc)


def test_joint_space_length_of_a_helix():
    """θ = (r cos ωt, r sin ωt, c t) sampled every Δt: each chord is √((2r sin(ωΔt/2))² +
    (cΔt)²) exactly, so the polygon's length is (N−1) times that (to round-off of the sum,
    1e-12); the helix's arc, T √((rω)² + c²), is longer by about (ωΔt)²/24 relative
    (1.7e-7 here): within 1e-6."""
    r, om, c, T, n = 0.3, 2.0, 0.1, 4.0, 4001
    t = np.linspace(0.0, T, n)
    q = np.zeros((n, len(Q)))
    q[:, Q.THETA1], q[:, Q.THETA2], q[:, Q.THETA3] = r * np.cos(om * t), r * np.sin(om * t), c * t
    q[:, Q.X] = 2.0 * t  # a straight line at 2 m/s in the plane
    q[:, Q.PHI] = 5.0 * t  # not a joint: left out
    out = path_lengths(_res(q))
    dt = T / (n - 1)
    chords = (n - 1) * math.hypot(2 * r * math.sin(om * dt / 2), c * dt)
    assert math.isclose(out["path.arm_joint_rad"], chords, rel_tol=1e-12)
    assert math.isclose(out["path.arm_joint_rad"], T * math.hypot(r * om, c), rel_tol=1e-6)
    assert math.isclose(out["path.platform_xy_m"], 2.0 * T, rel_tol=1e-12)
    assert set(path_lengths(_res(q, arm=False))) == {"path.platform_xy_m"}


def test_length_stops_at_the_first_non_finite_sample():
    q = np.zeros((5, len(Q)))
    q[:, Q.X] = [0.0, 1.0, 2.0, np.nan, 10.0]
    assert path_lengths(_res(q, arm=False)) == {"path.platform_xy_m": 2.0}


def test_leaderboard_quotes_the_parts_path_with_its_unit():
    rows = [
        {"law": "a", "plant": "kinematic", "sample": s, "failed": False, **{col: v}}
        for s, (col, v) in enumerate([("path.arm_joint_rad", 1.0), ("path.arm_joint_rad", 3.0)])
    ]
    board = leaderboard.leaderboard(rows, {("a", "kinematic"): 2}, "arm")
    e = board["kinematic"][0]
    assert e["path"]["median"] == 2.0 and e["path"]["worst"] == 3.0
    md = leaderboard.markdown(board, "arm", None)
    assert "path (θ1, θ2, θ3) [rad]" in md and "| 2 / 3 |" in md
