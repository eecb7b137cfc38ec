"""``nhmm recover``: make the recordings of a killed run complete files again.

A run killed with SIGKILL (or a machine that lost power) cannot finish its
files: the MCAP has no summary or footer and may end inside a chunk, the
``.rrd`` has no footer. Both writers close a chunk every 0.5 s of simulated
time, so what is on disk is the run up to at most that long before the kill.

- MCAP: every record that decodes (schemas, channels, metadata, the messages
  of every complete chunk) is written again with the ``mcap`` writer, in the
  original order and with the original ids, and the file is finished (summary,
  footer, indexes): the standard ``mcap.reader.make_reader`` reads it.
- RRD: ``rerun rrd merge`` (the CLI that ships with ``rerun-sdk``) reads the
  stream up to the cut and writes it with a footer, keeping both stores (the
  recording and its blueprint): ``rerun rrd verify`` passes.

The originals are kept beside the new files as ``run.mcap.truncated`` and
``run.rrd.truncated``; the new file replaces the old one atomically.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from nhmm.errors import NhmmError

MCAP_MAGIC = b"\x89MCAP0\r\n"
RRD_MAGIC = b"RRF2"


@dataclass(frozen=True)
class Recovered:
    """What recovery did to one file."""

    path: Path
    action: str
    """"recovered", "complete" (nothing to do) or "missing"."""
    messages: int = 0
    """Messages (MCAP) or chunks (RRD) in the recovered file."""
    end_s: float | None = None
    """Last log time in the recovered file [s] (MCAP)."""


def has_magic(path: Path, magic: bytes) -> bool:
    """Whether the file at ``path`` starts with the bytes ``magic``."""
    with path.open("rb") as fh:
        return fh.read(len(magic)) == magic


def mcap_is_complete(path: Path) -> bool:
    """Whether the MCAP ends with its footer and closing magic (a finished file)."""
    size = path.stat().st_size
    if size < 2 * len(MCAP_MAGIC):
        return False
    with path.open("rb") as fh:
        fh.seek(size - len(MCAP_MAGIC))
        return fh.read() == MCAP_MAGIC


def recover_mcap(path: Path) -> Recovered:
    """Rewrite a cut MCAP as a complete one (see the module doc)."""
    from mcap.exceptions import McapError
    from mcap.records import Attachment, Channel, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader
    from mcap.writer import Writer

    if not path.is_file():
        return Recovered(path, "missing")
    if not has_magic(path, MCAP_MAGIC):
        raise NhmmError(f"{path}: not an MCAP file (no MCAP magic at its start)")
    if mcap_is_complete(path):
        return Recovered(path, "complete")
    tmp = path.with_name(path.name + ".recovering")
    schema_ids: dict[int, int] = {}
    channel_ids: dict[int, int] = {}
    n, last = 0, None
    with path.open("rb") as src, tmp.open("wb") as dst:
        w = Writer(dst)
        w.start(profile="", library="nhmm recover")
        try:
            for rec in StreamReader(src, skip_magic=False).records:
                if isinstance(rec, Schema):
                    schema_ids[rec.id] = w.register_schema(rec.name, rec.encoding, rec.data)
                elif isinstance(rec, Channel):
                    channel_ids[rec.id] = w.register_channel(
                        rec.topic,
                        rec.message_encoding,
                        schema_ids.get(rec.schema_id, 0),
                        dict(rec.metadata),
                    )
                elif isinstance(rec, Message) and rec.channel_id in channel_ids:
                    w.add_message(
                        channel_ids[rec.channel_id],
                        rec.log_time,
                        rec.data,
                        rec.publish_time,
                        rec.sequence,
                    )
                    n += 1
                    last = rec.log_time
                elif isinstance(rec, Metadata):
                    w.add_metadata(rec.name, dict(rec.metadata))
                elif isinstance(rec, Attachment):
                    w.add_attachment(
                        rec.create_time, rec.log_time, rec.name, rec.media_type, rec.data
                    )
        except (McapError, EOFError, ValueError, KeyError):
            pass  # the cut: everything before it is in the new file
        w.finish()
    _swap(path, tmp)
    return Recovered(path, "recovered", n, None if last is None else last / 1e9)


def rerun_cli() -> list[str]:
    """The ``rerun`` command of this environment (it comes with rerun-sdk)."""
    exe = Path(sys.executable).with_name("rerun")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "rerun"]


def rrd_verifies(path: Path) -> bool:
    """Whether ``rerun rrd verify`` accepts the file at ``path``."""
    env = dict(os.environ, RERUN_TELEMETRY_ENABLED="false")
    proc = subprocess.run(
        [*rerun_cli(), "rrd", "verify", str(path)], capture_output=True, env=env, check=False
    )
    return proc.returncode == 0


def recover_rrd(path: Path) -> Recovered:
    """Rewrite a cut ``.rrd`` with a footer (see the module doc)."""
    if not path.is_file():
        return Recovered(path, "missing")
    if not has_magic(path, RRD_MAGIC):
        raise NhmmError(f"{path}: not a Rerun .rrd file (no RRF2 magic at its start)")
    if rrd_verifies(path):
        return Recovered(path, "complete")
    tmp = path.with_name(path.name + ".recovering.rrd")
    env = dict(os.environ, RERUN_TELEMETRY_ENABLED="false", RUST_LOG="error")
    proc = subprocess.run(
        [*rerun_cli(), "rrd", "merge", str(path), "-o", str(tmp)],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    if proc.returncode != 0 or not rrd_verifies(tmp):
        tmp.unlink(missing_ok=True)
        raise NhmmError(f"{path}: rerun could not read what was written: {proc.stderr.strip()}")
    _swap(path, tmp)
    return Recovered(path, "recovered")


def _swap(path: Path, new: Path) -> None:
    """Keep the original as ``<name>.truncated``; put ``new`` in its place."""
    os.replace(path, path.with_name(path.name + ".truncated"))
    os.replace(new, path)


def recover_run(run_dir: Path) -> list[Recovered]:
    """Recover ``run.mcap`` and ``run.rrd`` of a run folder."""
    if not run_dir.is_dir():
        raise NhmmError(f"{run_dir}: not a run folder")
    out = [recover_mcap(run_dir / "run.mcap"), recover_rrd(run_dir / "run.rrd")]
    if all(r.action == "missing" for r in out):
        raise NhmmError(f"{run_dir}: holds neither run.mcap nor run.rrd")
    return out
