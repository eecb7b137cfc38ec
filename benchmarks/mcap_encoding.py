"""MCAP encodings measured on the same frames: nhmm's writer, its former all-JSON form, and
the Foxglove SDK's.

Records the frames of a 5 s run of 7.1 NCS on the mujoco plant (100 Hz, 501
frames, 22 bodies) once, then writes them (a) with nhmm's ``McapRecorder``
(protobuf ``foxglove.FrameTransforms`` for /tf, JSON + JSON Schema for the rest, the
``mcap`` package's writer), (b) the same with /tf as JSON (what nhmm wrote before), and
(c) with ``foxglove-sdk`` (``open_mcap``: protobuf /tf, JSON channels for the numeric
topics), alternating REPEATS times. Prints µs per frame (median), the ratios, and the
file sizes.

    .venv/bin/pip install foxglove-sdk && .venv/bin/python benchmarks/mcap_encoding.py
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from nhmm.recording.frames import Frame
from nhmm.recording.mcap_writer import McapRecorder
from nhmm.recording.session import RecordingSession, RecordOptions
from nhmm.run import simulate
from nhmm.scenario import load_scenario
from nhmm.state import ZETA_NAMES

REPEATS = 5
ROOT = Path(__file__).resolve().parents[1]


def frames_of_a_run(duration: float = 5.0) -> list[Frame]:
    """The frames a recorded 7.1 NCS mujoco run of ``duration`` [s] hands its recorders."""
    got: list[Frame] = []
    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")
    orig = RecordingSession.write

    def capture(self, i_log, t, q, zeta, zr, zrd):  # type: ignore[no-untyped-def]
        if self.recorders and not i_log % self.every:
            got.append(self.frame(t, q, zeta, zr, zrd))

    def capture_logged(self, rows):  # type: ignore[no-untyped-def]
        got.extend(self._frames_of(rows))  # a compiled run's frames, drawn from its log

    logged = RecordingSession.write_logged
    RecordingSession.write = capture  # type: ignore[method-assign]
    RecordingSession.write_logged = capture_logged  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory() as d:
            simulate(
                sc,
                plant="mujoco",
                duration=duration,
                progress=False,
                record_dir=Path(d),
                record=RecordOptions(rrd=False),
            )
    finally:
        RecordingSession.write = orig  # type: ignore[method-assign]
        RecordingSession.write_logged = logged  # type: ignore[method-assign]
    return got


class JsonTfRecorder(McapRecorder):
    """nhmm's recorder with /tf as JSON (its encoding before protobuf), for the ratio."""

    def _put_tf(self, t: float, xpos: list[list[float]], xquat: list[list[float]]) -> None:
        if "/tf_json" not in self._channels:
            sid = self._w.register_schema(
                name="foxglove.FrameTransforms", encoding="jsonschema", data=b"{}"
            )
            self._channels["/tf_json"] = self._w.register_channel(
                topic="/tf_json", message_encoding="json", schema_id=sid
            )
        ns = round(t * 1e9)
        stamp = {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}
        self._put(
            "/tf_json",
            t,
            {
                "transforms": [
                    {
                        "timestamp": stamp,
                        "parent_frame_id": "world",
                        "child_frame_id": name,
                        "translation": {"x": p[0], "y": p[1], "z": p[2]},
                        "rotation": {"x": r[1], "y": r[2], "z": r[3], "w": r[0]},
                    }
                    for name, p, r in zip(self._scene.bodies, xpos, xquat, strict=True)
                ]
            },
        )


def write_nhmm(frames: list[Frame], path: Path, scene, meta, cls=McapRecorder) -> float:
    t0 = time.perf_counter()
    rec = cls(path, scene, meta, has_platform=True, has_arm=True, motors=list(frames[0].torque))
    for f in frames:
        rec.write(f)
    rec.close()
    return (time.perf_counter() - t0) / len(frames) * 1e6


def write_sdk(frames: list[Frame], path: Path, bodies: tuple[str, ...]) -> float:
    import foxglove
    from foxglove.channels import FrameTransformsChannel
    from foxglove.messages import FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3

    t0 = time.perf_counter()
    ctx = foxglove.Context()
    writer = foxglove.open_mcap(str(path), allow_overwrite=True, context=ctx)
    tf = FrameTransformsChannel("/tf", context=ctx)
    num = {
        topic: foxglove.Channel(topic, schema={"type": "object"}, context=ctx)
        for topic in McapRecorder.TOPICS
        if topic != "/tf"
    }
    for f in frames:
        ns = round(f.t * 1e9)
        q = f.q
        num["/platform/pose"].log({"t": f.t, "x": q[0], "y": q[1], "theta": q[2]}, log_time=ns)
        num["/arm/joints"].log(
            {
                "t": f.t,
                **{
                    k: float(q[3 + i])
                    for i, k in enumerate(("theta1", "theta2", "theta3", "phi", "rho"))
                },
            },
            log_time=ns,
        )
        for topic, vec in (
            ("/state/zeta", f.zeta),
            ("/control/zeta_ref", f.zeta_ref),
            ("/control/zeta_ref_dot", f.zeta_ref_dot),
        ):
            num[topic].log(
                {"t": f.t, **dict(zip(ZETA_NAMES, vec.tolist(), strict=True))}, log_time=ns
            )
        num["/control/torque"].log({"t": f.t, **f.torque}, log_time=ns)
        num["/errors"].log({"t": f.t, **f.errors}, log_time=ns)
        num["/slip"].log({"t": f.t, **f.slip}, log_time=ns)
        stamp = Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)
        tf.log(
            FrameTransforms(
                transforms=[
                    FrameTransform(
                        timestamp=stamp,
                        parent_frame_id="world",
                        child_frame_id=name,
                        translation=Vector3(x=p[0], y=p[1], z=p[2]),
                        rotation=Quaternion(x=r[1], y=r[2], z=r[3], w=r[0]),
                    )
                    for name, p, r in zip(bodies, f.xpos.tolist(), f.xquat.tolist(), strict=True)
                ]
            ),
            log_time=ns,
        )
    writer.close()
    return (time.perf_counter() - t0) / len(frames) * 1e6


def measure(repeats: int = REPEATS, duration: float = 5.0) -> dict[str, float]:
    """The two writers on the same frames: µs per frame (medians), file sizes, the ratio."""
    from nhmm.kinematics.ncs_arm import GearRatios
    from nhmm.model import Parts
    from nhmm.plants.mujoco.plant import MujocoPlant
    from nhmm.recording.frames import scene_geometry

    frames = frames_of_a_run(duration)
    scene = scene_geometry(MujocoPlant(GearRatios(1.0, 1.0), Parts.BOTH).model)
    meta = {"scenario": {"name": "paper_7_1_arm_ncs"}}
    nhmm_us, json_us, sdk_us = [], [], []
    with tempfile.TemporaryDirectory() as d:
        pn, pj, ps = Path(d) / "nhmm.mcap", Path(d) / "json.mcap", Path(d) / "sdk.mcap"
        for _ in range(repeats):
            nhmm_us.append(write_nhmm(frames, pn, scene, meta))
            json_us.append(write_nhmm(frames, pj, scene, meta, JsonTfRecorder))
            sdk_us.append(write_sdk(frames, ps, scene.bodies))
        sn, sj, ss = pn.stat().st_size, pj.stat().st_size, ps.stat().st_size
    mn, mj, ms = (statistics.median(v) for v in (nhmm_us, json_us, sdk_us))
    return {
        "mcap_frames": float(len(frames)),
        "mcap_nhmm_writer_us_per_frame": mn,
        "mcap_all_json_writer_us_per_frame": mj,
        "mcap_sdk_writer_us_per_frame": ms,
        "mcap_nhmm_over_all_json_time_ratio": mn / mj,
        "mcap_sdk_over_nhmm_time_ratio": ms / mn,
        "mcap_nhmm_file_kib": sn / 1024,
        "mcap_all_json_file_kib": sj / 1024,
        "mcap_sdk_file_kib": ss / 1024,
    }


def main() -> None:
    for k, v in measure().items():
        print(f"{k:34s} {v:10.4g}")


if __name__ == "__main__":
    main()
