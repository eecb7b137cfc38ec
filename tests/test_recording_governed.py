"""A governed recorded run on the native path records what the per-step Python loop records:
the MCAP's messages (the ``/governor`` channel's λ, λ̇, s among them) with their log times,
and the .rrd's time series, to the bit."""

import numpy as np
import pytest

from conftest import SCENARIOS
from nhmm.recording.session import RecordOptions
from nhmm.run import simulate
from nhmm.scenario import load_scenario


def mcap_messages(path) -> dict[str, list[tuple[int, int, bytes]]]:
    """Each topic's messages as (log time, publish time, data), in the file's order."""
    from mcap.reader import make_reader

    out: dict[str, list[tuple[int, int, bytes]]] = {}
    with path.open("rb") as fh:
        for _, channel, msg in make_reader(fh).iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((msg.log_time, msg.publish_time, msg.data))
    return out


def rrd_series(path) -> dict[str, list[tuple[int, str]]]:
    """Each entity's rows on ``sim_time`` as (sim_time [ns], its components' values),
    sorted (the chunks' split and order are the writer's business)."""
    from rerun.chunk import RrdReader

    out: dict[str, list[tuple[int, str]]] = {}
    for ch in RrdReader(path).store().stream():
        rb = ch.to_record_batch()
        if "sim_time" not in rb.schema.names:
            continue
        t = rb.column("sim_time").cast("int64").to_pylist()
        cols = [n for n in rb.schema.names if ":" in n]  # the components (not row ids, times)
        values = zip(*(rb.column(n).to_pylist() for n in cols), strict=True)
        out.setdefault(ch.entity_path, []).extend(
            (ti, repr(v)) for ti, v in zip(t, values, strict=True)
        )
    return {k: sorted(v) for k, v in out.items()}


AT_FLUSH = ("/world/path", "/world/target")
"""Entities the .rrd writer logs at each flush, which its wall clock also times (every
0.25 s: :data:`nhmm.recording.rerun_writer.FLUSH_WALL_S`): their times are not the run's."""


# traction_7_2 keeps λ = 1 (cruises nearly throughout); paper_7_2 re-times its law from the
# start (the Python governor's steps, λ̇ != 0, among the cruise's). Both run natively
# (Plant.why_not_native is None). Every 2nd logged row is recorded (500 Hz at log_dt 1 ms,
# 250 Hz at 2 ms), so that rows after steps of the Python governor are among the frames.
@pytest.mark.parametrize(
    ("name", "log_dt"),
    [
        ("traction_7_2_platform_astolfi", 0.001),
        ("paper_7_2_platform_astolfi", 0.001),
        ("paper_7_2_platform_astolfi", 0.002),  # a logged row every 2nd control step
    ],
)
def test_a_governed_native_run_records_what_the_python_loop_records(
    name, log_dt, tmp_path, monkeypatch, compiled_path
):
    from nhmm.plants.mujoco.native.group import NativeGroup
    from nhmm.plants.mujoco.native.steps import NativeSteps
    from nhmm.recording.session import RecordingSession

    monkeypatch.setattr(NativeGroup, "rate_choice", False)  # the same Python governor: bits
    calls = []
    drawn = RecordingSession.write_logged
    monkeypatch.setattr(
        RecordingSession, "write_logged", lambda self, rows: calls.append(1) or drawn(self, rows)
    )
    sc = load_scenario(SCENARIOS / f"{name}.toml").with_overrides({"integration.log_dt": log_dt})
    opts = RecordOptions(rate_hz=500 if log_dt == 0.001 else 250)
    kw = dict(plant="mujoco", duration=1.0, progress=False, record=opts)
    native = simulate(sc, record_dir=tmp_path / "n", **kw)
    assert calls  # the native run drew its frames from its logged rows
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    loop = simulate(sc, record_dir=tmp_path / "p", **kw)
    assert native.status == loop.status and native.completed
    np.testing.assert_array_equal(native.q, loop.q)
    np.testing.assert_array_equal(native.governor, loop.governor)

    a, b = mcap_messages(tmp_path / "n" / "run.mcap"), mcap_messages(tmp_path / "p" / "run.mcap")
    frames = 501 if log_dt == 0.001 else 251  # t = 0, 2 ms (or 4 ms), ..., 1 s
    assert a.keys() == b.keys() and len(a["/governor"]) == frames
    for topic in a:
        assert a[topic] == b[topic], topic
    import json

    gov = [json.loads(d) for _, _, d in a["/governor"]]
    assert [m["t"] for m in gov] == pytest.approx(native.t[::2], abs=1e-12)
    assert all(set(m) == {"t", "lambda", "lambda_dot", "clock_s"} for m in gov)
    if name.startswith("paper"):  # the Python governor's rates are among the frames
        assert any(m["lambda_dot"] != 0.0 for m in gov)
        assert min(m["lambda"] for m in gov) < 1.0

    ra, rb = rrd_series(tmp_path / "n" / "run.rrd"), rrd_series(tmp_path / "p" / "run.rrd")
    assert ra.keys() == rb.keys() and len(ra["/signals/governor/lambda"]) == frames
    for entity in ra:
        if entity in AT_FLUSH:  # the last one: the whole path, at the last frame
            assert ra[entity][-1] == rb[entity][-1], entity
        else:
            assert ra[entity] == rb[entity], entity
