"""MCAP recording for Foxglove (and any MCAP reader).

Encoding: ``/tf``, the one large message per frame (a transform per body), is
protobuf ``foxglove.FrameTransforms`` from Foxglove's own generated classes
(``foxglove-schemas-protobuf``), its schema the FileDescriptorSet; every other
channel is JSON with JSON Schema (``jsonschema``), ``/scene`` with Foxglove's
``foxglove.SceneUpdate`` schema. Foxglove renders both in its 3D panel; the
``mcap`` package reads the JSON channels with ``json.loads`` and ``/tf`` with
``mcap-protobuf-support``'s decoder. Measured on the same 501 frames
(``benchmarks/mcap_encoding.py``): a JSON ``/tf`` costs about 250 µs of a frame's
290 µs, protobuf about 75 µs; floats are doubles in both.

Chunked: each chunk (at most ``chunk_size`` bytes, and closed every
``flush_s`` = 0.5 s of simulated time) is complete on disk once written, so a
killed run leaves every completed chunk decodable and loses at most the last
half second; ``nhmm recover`` rewrites such a file as a complete MCAP.

``/scene`` and ``/tf`` follow the official Foxglove JSON Schemas (every
required field present); the tests validate them against the vendored copies
in ``tests/foxglove_schemas/``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from mcap.writer import Writer
from mcap_protobuf.schema import build_file_descriptor_set

from nhmm.recording.frames import Frame, SceneGeometry
from nhmm.recording.mcap_schemas import (
    ERROR_UNITS,
    GOVERNOR_UNITS,
    SCENE_UPDATE_SCHEMA,
    SLIP_UNITS,
    ZETA_DOT_UNITS,
    ZETA_UNITS,
    described_schema,
    numbers_schema,
    torque_schema,
)
from nhmm.state import ZETA_NAMES


def _ns(t: float) -> int:
    return round(t * 1e9)


def _stamp(t: float) -> dict[str, int]:
    ns = _ns(t)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _quat(wxyz: Any) -> dict[str, float]:
    w, x, y, z = (float(v) for v in wxyz)
    return {"x": x, "y": y, "z": z, "w": w}


def _vec(v: Any) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def scene_update(scene: SceneGeometry) -> dict[str, Any]:
    """foxglove.SceneUpdate with one entity per body, its geoms as primitives in its frame."""
    entities = []
    for body, shapes in scene.geoms.items():
        cubes, spheres, cylinders = [], [], []
        for g in shapes:
            color = dict(zip("rgba", g.rgba, strict=True))
            pose = {"position": _vec(g.pos), "orientation": _quat(g.quat_wxyz)}
            hx, hy, hz = g.half_sizes
            full = _vec((2 * hx, 2 * hy, 2 * hz))
            if g.kind in ("box", "plane"):
                cubes.append({"pose": pose, "size": full, "color": color})
            elif g.kind in ("sphere", "ellipsoid"):
                spheres.append({"pose": pose, "size": full, "color": color})
            else:  # cylinder, or capsule drawn as a cylinder (end caps left out)
                r, half_len = g.size[0], g.size[1] + (g.size[0] if g.kind == "capsule" else 0.0)
                cylinders.append(
                    {
                        "pose": pose,
                        "size": _vec((2 * r, 2 * r, 2 * half_len)),
                        "bottom_scale": 1.0,
                        "top_scale": 1.0,
                        "color": color,
                    }
                )
        if cubes or spheres or cylinders:
            entities.append(
                {
                    "timestamp": _stamp(0.0),
                    "frame_id": body,
                    "id": body,
                    "lifetime": {"sec": 0, "nsec": 0},
                    "frame_locked": True,
                    "metadata": [],
                    "arrows": [],
                    "cubes": cubes,
                    "spheres": spheres,
                    "cylinders": cylinders,
                    "lines": [],
                    "triangles": [],
                    "texts": [],
                    "models": [],
                }
            )
    return {"deletions": [], "entities": entities}


class McapRecorder:
    """Writes one MCAP file per run (see module doc for the encoding)."""

    TOPICS = (
        "/platform/pose",
        "/arm/joints",
        "/state/zeta",
        "/control/zeta_ref",
        "/control/zeta_ref_dot",
        "/control/torque",
        "/errors",
        "/slip",
        "/governor",
        "/tf",
    )

    def __init__(
        self,
        path: Path,
        scene: SceneGeometry,
        metadata: dict[str, dict[str, str]],
        *,
        has_platform: bool,
        has_arm: bool,
        motors: list[str] | None = None,
        governed: bool = False,
        chunk_size: int = 256 * 1024,
        flush_s: float = 0.5,
    ) -> None:
        self.path = path
        self._fh = path.open("wb")
        self._w = Writer(self._fh, chunk_size=chunk_size)
        self._w.start(profile="", library="nhmm")
        self._scene = scene
        motors = motors or []
        self._channels: dict[str, int] = {}
        self._seq = 0
        self._flush_s = flush_s
        self._flushed_t = 0.0
        self.has_platform, self.has_arm = has_platform, has_arm
        for name, data in metadata.items():
            self._w.add_metadata(name, data)

        def channel(topic: str, schema: dict[str, Any]) -> None:
            sid = self._w.register_schema(
                name=schema["title"], encoding="jsonschema", data=json.dumps(schema).encode()
            )
            self._channels[topic] = self._w.register_channel(
                topic=topic, message_encoding="json", schema_id=sid
            )

        if has_platform:
            channel(
                "/platform/pose",
                numbers_schema("nhmm.PlatformPose", ["x", "y", "theta"], {"theta": "[rad]"}),
            )
        if has_arm:
            channel(
                "/arm/joints",
                numbers_schema("nhmm.ArmJoints", ["theta1", "theta2", "theta3", "phi", "rho"], {}),
            )
        channel("/state/zeta", numbers_schema("nhmm.Zeta", ZETA_NAMES, ZETA_UNITS))
        channel("/control/zeta_ref", numbers_schema("nhmm.ZetaRef", ZETA_NAMES, ZETA_UNITS))
        channel(
            "/control/zeta_ref_dot", numbers_schema("nhmm.ZetaRefDot", ZETA_NAMES, ZETA_DOT_UNITS)
        )
        channel("/control/torque", torque_schema(motors))
        channel(
            "/errors",
            described_schema("nhmm.Errors", ERROR_UNITS, "Each part's error to its target."),
        )
        channel(
            "/slip",
            described_schema(
                "nhmm.Slip", SLIP_UNITS, "How well the contacts enforce rolling (mujoco plant)."
            ),
        )
        if governed:  # an ungoverned run has nothing to say there
            channel(
                "/governor",
                described_schema(
                    "nhmm.Governor", GOVERNOR_UNITS, "The governor's re-timing of the law (λ, s)."
                ),
            )
        tf_schema = self._w.register_schema(
            name=FrameTransforms.DESCRIPTOR.full_name,
            encoding="protobuf",
            data=build_file_descriptor_set(FrameTransforms).SerializeToString(),
        )
        self._channels["/tf"] = self._w.register_channel(
            topic="/tf", message_encoding="protobuf", schema_id=tf_schema
        )
        self._tf = FrameTransforms()
        for name in scene.bodies:
            tr = self._tf.transforms.add()
            tr.parent_frame_id, tr.child_frame_id = "world", name
        channel("/scene", SCENE_UPDATE_SCHEMA)
        self._put("/scene", 0.0, scene_update(scene))

    def _add(self, topic: str, ns: int, data: bytes) -> None:
        """One message on ``topic`` at log (and publish) time ``ns``, numbered in order."""
        self._w.add_message(
            self._channels[topic], log_time=ns, publish_time=ns, data=data, sequence=self._seq
        )
        self._seq += 1

    def _put(self, topic: str, t: float, msg: dict[str, Any]) -> None:
        self._add(topic, _ns(t), json.dumps(msg).encode())

    def _put_tf(self, t: float, xpos: list[list[float]], xquat: list[list[float]]) -> None:
        """/tf: one FrameTransform per body (the message object is reused, its frames fixed)."""
        ns = _ns(t)
        sec, nsec = divmod(ns, 1_000_000_000)
        for tr, p, r in zip(self._tf.transforms, xpos, xquat, strict=True):
            tr.timestamp.seconds, tr.timestamp.nanos = sec, nsec
            tr.translation.x, tr.translation.y, tr.translation.z = p
            tr.rotation.w, tr.rotation.x, tr.rotation.y, tr.rotation.z = r  # MuJoCo: wxyz
        self._add("/tf", ns, self._tf.SerializeToString())

    def write(self, f: Frame) -> None:
        """Write one frame: its messages on each topic, at its time."""
        t = f.t
        q = f.q
        if self.has_platform:
            self._put("/platform/pose", t, {"t": t, "x": q[0], "y": q[1], "theta": q[2]})
        if self.has_arm:
            keys = ("theta1", "theta2", "theta3", "phi", "rho")
            self._put(
                "/arm/joints", t, {"t": t, **{k: float(q[3 + i]) for i, k in enumerate(keys)}}
            )
        for topic, vec in (
            ("/state/zeta", f.zeta),
            ("/control/zeta_ref", f.zeta_ref),
            ("/control/zeta_ref_dot", f.zeta_ref_dot),
        ):
            self._put(
                topic, t, {"t": t, **{k: float(v) for k, v in zip(ZETA_NAMES, vec, strict=True)}}
            )
        motors = [{"name": k, "torque_Nm": float(v)} for k, v in f.torque.items()]
        self._put("/control/torque", t, {"t": t, "motors": motors})
        self._put("/errors", t, {"t": t, **f.errors})
        self._put("/slip", t, {"t": t, **f.slip})
        if "/governor" in self._channels:
            self._put("/governor", t, {"t": t, **f.governor})
        self._put_tf(t, f.xpos.tolist(), f.xquat.tolist())

        if t - self._flushed_t >= self._flush_s:  # close the chunk: on disk if killed now
            self._w.flush()
            self._flushed_t = t

    def close(self) -> None:
        """Finish the file (its summary and footer) and close it."""
        try:
            self._w.finish()
        finally:
            self._fh.close()
