"""Recordings read back: MCAP with the mcap reader, .rrd with rerun's own tools."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import SCENARIOS, sigint_as_at_a_terminal
from nhmm.errors import ScenarioError
from nhmm.recording.inspect import inspect_mcap, inspect_rrd
from nhmm.recording.session import RecordOptions
from nhmm.run import simulate
from nhmm.scenario import load_scenario
from nhmm.state import Q

RERUN = Path(sys.executable).with_name("rerun")


def decode(schema, channel, data: bytes) -> dict:
    """A message as a dict: JSON as it is; protobuf (/tf) through Foxglove's own generated
    class for the schema name, field names kept."""
    if channel.message_encoding == "json":
        return json.loads(data)
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from google.protobuf.json_format import MessageToDict

    assert channel.message_encoding == "protobuf" and schema.encoding == "protobuf"
    assert schema.name == FrameTransforms.DESCRIPTOR.full_name
    return MessageToDict(FrameTransforms.FromString(data), preserving_proto_field_name=True)


def read_mcap(path):
    from mcap.reader import make_reader

    with path.open("rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        msgs = {}
        for schema, channel, msg in reader.iter_messages():
            msgs.setdefault(channel.topic, []).append(
                (schema.name, decode(schema, channel, msg.data))
            )
    return summary, msgs


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec")
    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    res = simulate(
        sc, duration=2.0, progress=False, record_dir=out, record=RecordOptions(rate_hz=50)
    )
    return res, out


def test_mcap_reads_back(recorded):
    res, out = recorded
    summary, msgs = read_mcap(out / "run.mcap")
    k = 20  # 50 Hz from 1 kHz logging
    n = res.steps // k + 1
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert topics == {
        "/platform/pose": "nhmm.PlatformPose",
        "/arm/joints": "nhmm.ArmJoints",
        "/state/zeta": "nhmm.Zeta",
        "/control/zeta_ref": "nhmm.ZetaRef",
        "/control/zeta_ref_dot": "nhmm.ZetaRefDot",
        "/control/torque": "nhmm.Torque",
        "/errors": "nhmm.Errors",
        "/slip": "nhmm.Slip",
        "/tf": "foxglove.FrameTransforms",
        "/scene": "foxglove.SceneUpdate",
    }
    for topic in topics:
        assert len(msgs[topic]) == (1 if topic == "/scene" else n), topic
    joints = np.array(
        [[m["theta1"], m["theta2"], m["theta3"], m["phi"]] for _, m in msgs["/arm/joints"]]
    )
    assert np.array_equal(joints, res.q[::k, Q.THETA1 : Q.PHI + 1])
    zr = np.array(
        [[m[key] for key in ("v", "omega", "eta1", "eta2")] for _, m in msgs["/control/zeta_ref"]]
    )
    assert np.array_equal(zr, res.zeta_ref[::k])
    times = [m["t"] for _, m in msgs["/state/zeta"]]
    assert np.array_equal(times, res.t[::k])
    tf = msgs["/tf"][-1][1]["transforms"]
    assert {t["child_frame_id"] for t in tf} >= {"chassis", "ncs_arm/link1", "ncs_arm/gear1_ball"}
    scene = msgs["/scene"][0][1]["entities"]
    assert any(e["frame_id"] == "chassis" and e["cubes"] for e in scene)
    meta = {m.name: m for m in _metadata(out / "run.mcap")}
    assert json.loads(meta["scenario"].metadata["json"])["name"] == "paper_7_1_arm_ncs"
    assert set(meta["versions"].metadata) >= {"nhmm", "mujoco"}
    assert len(meta["model"].metadata["sha256"]) == 64


def _metadata(path):
    from mcap.reader import make_reader

    with path.open("rb") as fh:
        return list(make_reader(fh).iter_metadata())


def test_rrd_verifies_and_reads_back(recorded):
    res, out = recorded
    rrd = out / "run.rrd"
    proc = subprocess.run([str(RERUN), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    info = inspect_rrd(rrd)
    n = res.steps // 20 + 1
    assert info["scenario"] == "paper_7_1_arm_ncs"
    assert info["entities"]["/world/chassis"] == n
    assert info["entities"]["/signals/joints/theta2"] == n
    # ζ: one entity of four series for actual, one for reference (+1 row: their static style)
    assert info["entities"]["/signals/zeta/actual"] == info["entities"]["/signals/zeta/reference"]
    assert info["entities"]["/signals/zeta/actual"] == n + 1
    assert info["entities"]["/world/chassis/chassis_box"] == 1  # static geometry
    assert info["time_span_s"] == pytest.approx([0.0, res.t[-1]])
    from rerun.chunk import RrdReader

    values = []
    for ch in RrdReader(rrd).store().stream():
        if ch.entity_path == "/signals/joints/theta2":
            rb = ch.to_record_batch()
            t = rb.column("sim_time").cast("int64").to_numpy()
            v = [x[0] for x in rb.column("Scalars:scalars").to_pylist()]
            values.extend(zip(t, v, strict=True))
    values.sort()
    assert np.array_equal([v for _, v in values], res.q[::20, Q.THETA2])


def test_record_rate_must_divide(tmp_path):
    sc = load_scenario(SCENARIOS / "paper_7_2_platform_astolfi.toml")
    with pytest.raises(ScenarioError, match=r"record\.rate_hz"):
        simulate(
            sc, duration=0.1, progress=False, record_dir=tmp_path, record=RecordOptions(rate_hz=300)
        )


def test_error_mid_run_leaves_complete_recordings(tmp_path):
    """A chart error stops the run; both files are finalized and read back."""
    path = tmp_path / "wild.toml"
    path.write_text(
        (SCENARIOS / "paper_7_1_arm_astolfi.toml")
        .read_text()
        .replace("phi_target = 2.0", "phi_target = 0.05")
    )
    res = simulate(load_scenario(path), progress=False, record_dir=tmp_path)
    assert res.status.startswith("error at t = ")
    info = inspect_mcap(tmp_path / "run.mcap")
    assert info["complete"]
    assert info["topics"]["/arm/joints"]["messages"] >= 1
    proc = subprocess.run(
        [str(RERUN), "rrd", "verify", str(tmp_path / "run.rrd")], capture_output=True
    )
    assert proc.returncode == 0


def _child(out: Path) -> subprocess.Popen:
    code = (
        "import sys; from nhmm.cli import main; "
        f"sys.exit(main(['run', 'paper_7_1_arm_ncs', '--out', {str(out)!r}, '--duration', '600']))"
    )
    env = dict(os.environ, RERUN_TELEMETRY_ENABLED="false")
    return subprocess.Popen(
        [sys.executable, "-c", code],
        env=env,
        stderr=subprocess.PIPE,
        preexec_fn=sigint_as_at_a_terminal,
    )


def _wait_for_bytes(path: Path, nbytes: int, proc: subprocess.Popen, timeout: float = 120) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists() and path.stat().st_size >= nbytes:
            return
        if proc.poll() is not None:
            raise AssertionError(f"child ended early: {proc.stderr.read().decode()}")
        time.sleep(0.1)
    raise AssertionError(f"{path} did not grow to {nbytes} bytes")


def test_killed_run_leaves_decodable_chunks(tmp_path):
    """kill -9 after a few chunks: every message of every completed chunk decodes."""
    from mcap.exceptions import McapError
    from mcap.records import Chunk, Message
    from mcap.stream_reader import StreamReader

    out = tmp_path / "killed"
    proc = _child(out)
    try:
        _wait_for_bytes(out / "run.mcap", 300_000, proc)
    finally:
        proc.kill()
        proc.wait()
    decoded = 0
    chunks = 0
    with (out / "run.mcap").open("rb") as fh:
        try:
            for rec in StreamReader(fh, emit_chunks=True).records:
                if isinstance(rec, Chunk):
                    chunks += 1
            # not reached: the file is truncated
        except (McapError, EOFError, ValueError):
            pass
    with (out / "run.mcap").open("rb") as fh:
        try:
            for rec in StreamReader(fh).records:
                if isinstance(rec, Message):
                    json.loads(rec.data)
                    decoded += 1
        except (McapError, EOFError, ValueError):
            pass
    assert chunks >= 2
    assert decoded > 0
    assert not inspect_mcap(out / "run.mcap")["complete"]


def test_ctrl_c_finalizes_both_files(tmp_path):
    out = tmp_path / "interrupted"
    proc = _child(out)
    try:
        _wait_for_bytes(out / "run.mcap", 100_000, proc)
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(timeout=120)
    finally:
        proc.kill()
    assert rc == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"].startswith("interrupted at t = ")
    assert inspect_mcap(out / "run.mcap")["complete"]
    proc = subprocess.run([str(RERUN), "rrd", "verify", str(out / "run.rrd")], capture_output=True)
    assert proc.returncode == 0


def test_ideal_plant_records_torques(tmp_path):
    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    res = simulate(sc, plant="ideal", duration=0.1, progress=False, record_dir=tmp_path)
    _, msgs = read_mcap(tmp_path / "run.mcap")
    last = msgs["/control/torque"][-1][1]
    assert set(last) == {"t", "motors"}
    by_name = {m["name"]: m["torque_Nm"] for m in last["motors"]}
    assert list(by_name) == res.torque_names
    assert by_name["ncs_arm/joint1"] == res.torque[-1, res.torque_names.index("ncs_arm/joint1")]


SCHEMAS = Path(__file__).with_name("foxglove_schemas")


def test_scene_and_tf_follow_the_official_foxglove_schemas(recorded):
    """Every /scene message validates against Foxglove's own JSON Schema (vendored from
    @foxglove/schemas 2.1.0, tests/foxglove_schemas/); every /tf message is Foxglove's
    protobuf FrameTransforms: its schema record is that message's FileDescriptorSet, each
    message parses with Foxglove's generated class and carries a unit quaternion per body."""
    import jsonschema
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from google.protobuf.descriptor_pb2 import FileDescriptorSet
    from mcap.reader import make_reader

    _, out = recorded
    _, msgs = read_mcap(out / "run.mcap")
    schema = json.loads((SCHEMAS / "SceneUpdate.json").read_text())
    validator = jsonschema.Draft7Validator(schema)
    errors = [e.message for _, m in msgs["/scene"] for e in validator.iter_errors(m)]
    assert errors == [], errors[:5]
    with (out / "run.mcap").open("rb") as fh:
        tf = [(s, m) for s, c, m in make_reader(fh).iter_messages(topics=["/tf"])]
    fds = FileDescriptorSet.FromString(tf[0][0].data)
    assert "foxglove/FrameTransforms.proto" in {f.name for f in fds.file}
    bodies = {t["child_frame_id"] for t in msgs["/tf"][0][1]["transforms"]}
    for _, m in tf:
        parsed = FrameTransforms.FromString(m.data)
        assert {t.child_frame_id for t in parsed.transforms} == bodies
        for t in parsed.transforms:
            q = t.rotation
            assert t.parent_frame_id == "world"
            assert abs(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1.0) < 1e-9


def test_rrd_slip_signals_start_with_the_run(tmp_path):
    """The t = 0 frame has no slip yet; the slip entities still hold every later frame
    (the first flush used to drop them all)."""
    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    res = simulate(
        sc,
        plant="mujoco",
        duration=1.2,
        progress=False,
        record_dir=tmp_path,
        record=RecordOptions(mcap=False),
    )
    info = inspect_rrd(tmp_path / "run.rrd")
    frames = info["entities"]["/signals/joints/theta1"]
    assert frames == len(res.t[::10])
    assert info["entities"]["/signals/slip/gear_tangential_mps"] == frames - 1


def _child_mujoco(out: Path) -> subprocess.Popen:
    """A recorded mujoco run that reports its progress (tqdm) on stderr."""
    code = (
        "from pathlib import Path; from nhmm.run import simulate; "
        "from nhmm.scenario import load_scenario; "
        f"simulate(load_scenario({str(SCENARIOS / 'paper_7_1_arm_ncs.toml')!r}), "
        f"plant='mujoco', duration=600, progress=True, record_dir=Path({str(out)!r}))"
    )
    env = dict(os.environ, RERUN_TELEMETRY_ENABLED="false")
    return subprocess.Popen([sys.executable, "-c", code], env=env, stderr=subprocess.PIPE)


def _progress_steps(proc: subprocess.Popen, at_least: int, timeout: float = 300) -> int:
    """Read the child's tqdm output until it reports >= at_least steps; that count."""
    import re

    buf = b""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        chunk = os.read(proc.stderr.fileno(), 4096)
        if not chunk:
            raise AssertionError(f"child ended early: {buf.decode(errors='replace')[-2000:]}")
        buf += chunk
        counts = [int(m) for m in re.findall(rb"\| *(\d+)/\d+ \[", buf)]
        if counts and counts[-1] >= at_least:
            return counts[-1]
    raise AssertionError("no progress reported")


def test_kill_9_then_recover_gives_complete_files(tmp_path):
    """kill -9 mid-run; `nhmm recover` rewrites both files: the standard mcap reader
    reads every message, `rerun rrd verify` passes, and little simulated time is lost:
    the MCAP writer closes a chunk every 0.5 s, the Rerun writer sends its buffer every
    2 s of simulated time (or 0.25 s of wall time, later than that at this run's speed);
    each bound below adds 0.5 s for the queued stretches (2 × 0.1 s) and the progress
    line's lag behind the run."""
    from mcap.reader import make_reader

    from nhmm.cli import main

    out = tmp_path / "killed"
    proc = _child_mujoco(out)
    try:
        steps = _progress_steps(proc, 4000)  # 1 ms control steps: >= 4 s simulated
        proc.kill()
    finally:
        proc.kill()
        proc.wait()
    t_seen = steps * 1e-3  # the run was at least this far when killed
    assert not inspect_mcap(out / "run.mcap")["complete"]
    assert not inspect_rrd(out / "run.rrd")["complete"]
    with (out / "run.mcap").open("rb") as fh:  # the defect: the standard reader fails
        with pytest.raises(Exception):  # noqa: B017 - whichever mcap error it is
            list(make_reader(fh).iter_messages())
    assert main(["recover", str(out)]) == 0
    assert (out / "run.mcap.truncated").is_file() and (out / "run.rrd.truncated").is_file()
    with (out / "run.mcap").open("rb") as fh:
        reader = make_reader(fh)
        stats = reader.get_summary().statistics
        n = sum(1 for _ in reader.iter_messages())
    assert n == stats.message_count > 0
    mcap_end = stats.message_end_time / 1e9
    assert mcap_end >= t_seen - (0.5 + 0.5)
    proc = subprocess.run([str(RERUN), "rrd", "verify", str(out / "run.rrd")], capture_output=True)
    assert proc.returncode == 0, proc.stderr
    rrd = inspect_rrd(out / "run.rrd")
    assert rrd["complete"] and rrd["time_span_s"][1] >= t_seen - (2.0 + 0.5)
    assert main(["recover", str(out)]) == 0  # complete files are left alone
    assert inspect_mcap(out / "run.mcap")["complete"]


def test_inspect_refuses_files_that_are_not_recordings(tmp_path, capsys):
    from nhmm.cli import main

    fake = tmp_path / "notes.mcap"
    fake.write_text("not a recording")
    assert main(["inspect", str(fake)]) == 2
    assert "not an MCAP file" in capsys.readouterr().err
    fake_rrd = tmp_path / "notes.rrd"
    fake_rrd.write_bytes(b"\x00" * 64)
    assert main(["inspect", str(fake_rrd)]) == 2
    assert main(["recover", str(tmp_path / "nowhere")]) == 2


def test_every_message_validates_against_its_registered_schema(tmp_path):
    """nhmm.Torque, nhmm.Errors, nhmm.Slip (and every other channel) carry real JSON Schemas
    (fields with units, no undeclared field); each message of a mujoco run validates."""
    import jsonschema
    from mcap.reader import make_reader

    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    simulate(sc, plant="mujoco", duration=0.3, progress=False, record_dir=tmp_path)
    counts: dict[str, int] = {}
    with (tmp_path / "run.mcap").open("rb") as fh:
        for schema, channel, msg in make_reader(fh).iter_messages():
            if channel.message_encoding == "protobuf":  # /tf: checked in the test above
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                continue
            spec = json.loads(schema.data)
            jsonschema.validate(json.loads(msg.data), spec)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if schema.name in ("nhmm.Torque", "nhmm.Errors", "nhmm.Slip"):
                assert all(p.get("description") for p in spec["properties"].values())
    assert counts["/control/torque"] == counts["/slip"] == counts["/tf"] == 31


def test_foxglove_layout_follows_a_frame_that_tf_has(tmp_path):
    """docs/foxglove_layout.json's 3D panel follows a frame /tf has, on a full-robot mujoco
    run (its plots' message paths: tests/test_foxglove_paths.py)."""
    layout = json.loads((Path(__file__).parents[1] / "docs" / "foxglove_layout.json").read_text())
    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    simulate(sc, plant="mujoco", duration=0.05, progress=False, record_dir=tmp_path)
    _, msgs = read_mcap(tmp_path / "run.mcap")
    frames = {t["child_frame_id"] for t in msgs["/tf"][0][1]["transforms"]}
    assert layout["configById"]["3D!robot"]["followTf"] in frames


def test_a_native_run_records_what_the_python_loop_records(tmp_path, monkeypatch, compiled_path):
    """A compiled run hands its recorders the logged rows (they draw the frames on their
    thread, poses from the logged qpos); the MCAP it writes holds the same messages, to
    the bit, as the Python loop's, which reads the live plant at each frame."""
    from nhmm.plants.mujoco.native.steps import NativeSteps
    from nhmm.recording.session import RecordingSession

    calls = []
    drawn = RecordingSession.write_logged
    monkeypatch.setattr(
        RecordingSession, "write_logged", lambda self, rows: calls.append(1) or drawn(self, rows)
    )
    sc = load_scenario(SCENARIOS / "paper_7_1_arm_ncs.toml")
    native = simulate(sc, plant="mujoco", duration=0.6, progress=False, record_dir=tmp_path / "n")
    assert calls  # the native run drew its frames from the log
    monkeypatch.setattr(NativeSteps, "of", classmethod(lambda cls, plants: None))
    loop = simulate(sc, plant="mujoco", duration=0.6, progress=False, record_dir=tmp_path / "p")
    assert native.status == loop.status and native.completed
    np.testing.assert_array_equal(native.q, loop.q)
    a, b = read_mcap(tmp_path / "n" / "run.mcap")[1], read_mcap(tmp_path / "p" / "run.mcap")[1]
    assert a.keys() == b.keys() and len(a["/tf"]) == 61
    for topic in a:
        assert a[topic] == b[topic], topic


def test_the_rerun_path_stays_bounded_on_a_long_run(tmp_path, monkeypatch):
    """The chassis' path is re-sent whole at each flush: bounded, it grows the file
    linearly with the run, not with its square. It keeps its start and its newest point."""
    from nhmm.kinematics.ncs_arm import GearRatios
    from nhmm.model import Parts
    from nhmm.plants.mujoco.plant import MujocoPlant
    from nhmm.recording import rerun_writer
    from nhmm.recording.frames import Frame, scene_geometry
    from nhmm.recording.rerun_writer import RerunRecorder

    monkeypatch.setattr(rerun_writer, "TRAIL_POINTS", 50)  # the rule, not its size

    plant = MujocoPlant(GearRatios(1.0, 1.0), Parts.PLATFORM)
    scene = scene_geometry(plant.model)
    rec = RerunRecorder(
        tmp_path / "run.rrd",
        scene,
        name="trail",
        properties={},
        has_platform=True,
        has_arm=False,
        flush_s=10.0,
    )
    nb = len(scene.bodies)
    n = 3 * 50 + 7
    z = np.zeros(4)
    for i in range(n):
        q = np.array([np.cos(i / 100), np.sin(i / 100), 0.0])
        rec.write(Frame(i * 0.01, q, z, z, z, np.zeros((nb, 3)), np.tile([1.0, 0, 0, 0], (nb, 1))))
        assert len(rec._trail) <= 50
    rec.close()
    assert rec._trail[0][:2] == [1.0, 0.0]
    assert rec._trail[-1][:2] == [float(np.cos((n - 1) / 100)), float(np.sin((n - 1) / 100))]


def test_rerun_layout_shows_every_slip_signal_and_names_the_zeta_colours():
    """The viewer's slip panels (one per kind of unit, each of at most 4 series so that
    its legend stays small) hold every field the slip meter writes, once; the ζ plot, which
    has no legend, names each series by the colour the recorder gives it."""
    from nhmm.recording.mcap_schemas import SLIP_UNITS
    from nhmm.recording.rerun_layout import COLOR_NAMES, SLIP_PANELS, ZETA_COLORS, zeta_title

    shown = [k for keys in SLIP_PANELS.values() for k in keys]
    assert sorted(shown) == sorted(SLIP_UNITS) and all(len(v) <= 4 for v in SLIP_PANELS.values())
    title = zeta_title()
    words = {"v": "v", "omega": "ω", "eta1": "η1", "eta2": "η2"}
    for k, rgb in ZETA_COLORS.items():
        assert f"{words[k]} " in title and COLOR_NAMES[rgb] in title
    assert len(set(COLOR_NAMES.values())) == len(ZETA_COLORS)
