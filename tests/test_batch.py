import numpy as np

from conftest import base_scenario
from nhmm.batch import simulate_platform_astolfi
from nhmm.control.astolfi import AstolfiLaw
from nhmm.run import simulate
from nhmm.scenario import parse_scenario


def test_batch_equals_single_runs(rng):
    """Every batched trajectory equals the single-run kinematic plant's (same RK4) to 1e-12."""
    starts = np.column_stack((rng.uniform(-2, 2, (5, 2)), rng.uniform(-2.5, 2.5, 5)))
    law = AstolfiLaw.from_poles(3, 1.0)
    batch = simulate_platform_astolfi(starts, law, dt=0.001, steps=2000, keep_trajectory=True)
    assert batch.trajectory is not None
    for i, s in enumerate(starts):
        sc = parse_scenario(
            base_scenario(
                duration=2.0,
                platform={"start": s.tolist(), "controller": {"kind": "astolfi", "k": 1.0}},
            )
        )
        res = simulate(sc, progress=False)
        assert np.allclose(batch.trajectory[:, i], res.q[:, :3], rtol=0, atol=1e-12)


# ----- the mujoco batch (nhmm.run_batch) --------------------------------------------------

MUJOCO_S = 0.05
FIELDS = ("t", "q", "zeta", "zeta_ref", "zeta_ref_dot", "torque")


def _same(batched, single, what):
    """Bit for bit: the batch runs the same kernels on the same numbers."""
    assert batched.status == single.status, what
    assert batched.steps == single.steps, what
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(batched, f), getattr(single, f), f"{what} {f}")
    assert batched.extra == single.extra, what


def test_mujoco_batch_equals_single_runs_on_every_bundled_scenario(compiled_path):
    """Every bundled scenario in one batch on 2 threads: each result equals its own
    simulate() (the compiled ones are batched, the others run one by one)."""
    from nhmm.bundled import bundled_scenarios
    from nhmm.run_batch import simulate_batch
    from nhmm.scenario import load_scenario

    scs = [load_scenario(p) for p in bundled_scenarios()]
    batched = simulate_batch(scs, duration=MUJOCO_S, threads=2)
    assert len(batched) == len(scs)
    for sc, res in zip(scs, batched, strict=True):
        _same(res, simulate(sc, plant="mujoco", duration=MUJOCO_S, progress=False), sc.name)
    # the bench's scenario and the demo's open loop are among the batched ones
    from nhmm.controllers import build_controller
    from nhmm.plants import make_plant
    from nhmm.run_plan import start

    batchable = []
    for sc in scs:
        ctrl, plant = build_controller(sc, "mujoco"), make_plant("mujoco", sc)
        start(sc, "mujoco", ctrl, plant, sc.integration.control_dt or sc.integration.dt)
        if plant.why_not_native(ctrl) is None:
            batchable.append(sc.name)
    assert {"paper_7_1_arm_ncs", "smooth_7_1_arm_ncs"} <= set(batchable)


def _variant(tmp_path, i, start, replace=(), extra=""):
    """paper_7_1_arm_ncs with its own start, plan length T, gain Km and duration."""
    from conftest import SCENARIOS
    from nhmm.scenario import load_scenario

    text = (SCENARIOS / "paper_7_1_arm_ncs.toml").read_text()
    text = text.replace("start = [0.0, 0.0, 0.0]", f"start = {start}")
    text = text.replace("T = 10.0", f"T = {6 + i}.0").replace("Km = 200.0", f"Km = {150 + 25 * i}")
    text = text.replace("duration = 20.0", f"duration = {(4 - i % 2) / 10}")
    for a, b in replace:
        text = text.replace(a, b)
    p = tmp_path / f"v{i}.toml"
    p.write_text(text + extra)
    return load_scenario(p)


def test_mujoco_batch_per_robot_parameters_and_a_failure(tmp_path):
    """Robots with their own start, plan, gain, gear ratios, plant masses and duration in
    one table, one of them tipping over: each equals its single run; the failure stops
    only its robot, with the single run's status."""
    from nhmm.run_batch import simulate_batch

    scs = [
        _variant(tmp_path, 0, "[0.0, 0.0, 0.0]"),
        _variant(tmp_path, 1, "[0.0, 0.02, 0.01]", extra="\n[perturbation]\nlink_mass = 1.3\n"),
        _variant(tmp_path, 2, "[0.0, -1.0, 0.0]"),  # the lurch of test_bad_input: tips over
        _variant(
            tmp_path, 3, "[0.01, 0.0, -0.01]", (("a2 = 1.0\na3 = 1.0", "a2 = 1.2\na3 = 0.9"),)
        ),
    ]
    assert scs[3].robot.a2 == 1.2 and scs[1].duration == 0.3
    batched = simulate_batch(scs, threads=2)
    singles = [simulate(sc, plant="mujoco", progress=False) for sc in scs]
    for i, (b, s) in enumerate(zip(batched, singles, strict=True)):
        _same(b, s, f"robot {i}")
    assert "tipped over" in batched[2].status
    assert all(r.completed for i, r in enumerate(batched) if i != 2)
    assert batched[1].steps == 300 and batched[0].steps == 400


def test_mujoco_batch_refuses_bad_threads():
    import pytest

    from nhmm.errors import NhmmError
    from nhmm.run_batch import simulate_batch

    with pytest.raises(NhmmError, match="threads"):
        simulate_batch([], threads=0)
