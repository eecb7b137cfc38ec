"""``nhmm inspect``: what a recording holds (topics or entities, counts, time span, scenario)."""

from __future__ import annotations

import json
import os
import warnings
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

from nhmm.errors import NhmmError
from nhmm.recording.recover import MCAP_MAGIC, RRD_MAGIC, has_magic, mcap_is_complete


def inspect_mcap(path: Path) -> dict[str, Any]:
    """Channels with schema and message count, time span, metadata; reads truncated files too."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, int]] = {}
    counts: Counter[int] = Counter()
    meta: dict[str, dict[str, str]] = {}
    t0 = t1 = None
    complete = mcap_is_complete(path)
    with path.open("rb") as fh:
        try:
            for rec in StreamReader(fh, skip_magic=False).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec.name
                elif isinstance(rec, Channel):
                    channels[rec.id] = (rec.topic, rec.schema_id)
                elif isinstance(rec, Message):
                    counts[rec.channel_id] += 1
                    t0 = rec.log_time if t0 is None else min(t0, rec.log_time)
                    t1 = rec.log_time if t1 is None else max(t1, rec.log_time)
                elif isinstance(rec, Metadata):
                    meta[rec.name] = dict(rec.metadata)
        except (McapError, EOFError, ValueError):
            complete = False
    topics = {
        topic: {"schema": schemas.get(sid, "?"), "messages": counts[cid]}
        for cid, (topic, sid) in sorted(channels.items(), key=lambda kv: kv[1][0])
    }
    return {
        "file": str(path),
        "format": "mcap",
        "complete": complete,
        "topics": topics,
        "time_span_s": [t0 / 1e9, t1 / 1e9] if t0 is not None and t1 is not None else None,
        "scenario": meta.get("scenario", {}).get("name"),
        "metadata": {k: v for k, v in meta.items() if k != "scenario"},
    }


def inspect_rrd(path: Path) -> dict[str, Any]:
    """Entity paths with row counts, the sim_time span, recording id and properties."""
    os.environ.setdefault("RERUN_TELEMETRY_ENABLED", "false")
    import pyarrow.compute as pc
    from rerun.chunk import RrdReader

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reader = RrdReader(path)
    complete = not any("no footer" in str(w.message) for w in caught)
    rows: dict[str, int] = defaultdict(int)
    props: dict[str, Any] = {}
    lo = hi = None
    chunks = reader.store().stream() if complete else reader.stream().to_chunks()
    for ch in _until_cut(chunks):
        ep = ch.entity_path
        rb = ch.to_record_batch()
        if ep.startswith("/__properties/"):
            if "value" in rb.schema.names and rb.num_rows:
                value = rb.column("value")[0].as_py()
                props[ep.removeprefix("/__properties/")] = value[0] if value else None
            continue
        rows[ep] += ch.num_rows
        if "sim_time" in rb.schema.names and rb.num_rows:
            col = rb.column("sim_time").cast("int64")
            a, b = pc.min(col).as_py(), pc.max(col).as_py()
            lo = a if lo is None else min(lo, a)
            hi = b if hi is None else max(hi, b)
    recs = reader.recordings()
    return {
        "file": str(path),
        "format": "rrd",
        "complete": complete,
        "recordings": [r.recording_id for r in recs],
        "entities": dict(sorted(rows.items())),
        "time_span_s": [lo / 1e9, hi / 1e9] if lo is not None and hi is not None else None,
        "scenario": props.get("scenario.name"),
        "properties": {k: v for k, v in props.items() if k != "scenario.json"},
    }


def _until_cut(chunks: Any) -> Any:
    """The chunks of a stream up to where a cut file stops decoding."""
    it = iter(chunks)
    while True:
        try:
            yield next(it)
        except StopIteration:
            return
        except (OSError, ValueError, RuntimeError):
            return


def inspect_file(path: Path) -> dict[str, Any]:
    """What a recording holds; a cut file is read up to the cut (``complete`` false).

    Raises:
        NhmmError: No such file, or not an MCAP / Rerun file (by its magic bytes).
    """
    if not path.is_file():
        raise NhmmError(f"{path}: no such file")
    if path.suffix == ".mcap":
        if not has_magic(path, MCAP_MAGIC):
            raise NhmmError(f"{path}: not an MCAP file (no MCAP magic at its start)")
        return inspect_mcap(path)
    if path.suffix == ".rrd":
        if not has_magic(path, RRD_MAGIC):
            raise NhmmError(f"{path}: not a Rerun .rrd file (no RRF2 magic at its start)")
        return inspect_rrd(path)
    raise NhmmError(f"{path}: unknown recording type {path.suffix!r}; allowed: .mcap, .rrd")


def format_report(info: dict[str, Any]) -> str:
    """What ``nhmm inspect`` prints of a recording (from :func:`inspect_file`'s dict)."""
    lines = [f"{info['file']} ({info['format']})"]
    lines.append(f"  scenario: {info.get('scenario')}")
    span = info.get("time_span_s")
    lines.append(f"  time span: {span[0]:.6g} .. {span[1]:.6g} s" if span else "  time span: -")
    lines.append(
        "  complete: yes"
        if info["complete"]
        else "  complete: NO (cut short, e.g. a killed run; `nhmm recover RUN_DIR` repairs it)"
    )
    if info["format"] == "mcap":
        lines.append("  topics:")
        width = max((len(t) for t in info["topics"]), default=0)
        for topic, d in info["topics"].items():
            lines.append(f"    {topic.ljust(width)}  {d['messages']:8d}  {d['schema']}")
        for name, md in info["metadata"].items():
            lines.append(f"  {name}: " + json.dumps(md))
    else:
        lines.append(f"  recordings: {', '.join(info['recordings'])}")
        lines.append(f"  entities ({len(info['entities'])}):")
        width = max((len(e) for e in info["entities"]), default=0)
        for ep, n in info["entities"].items():
            lines.append(f"    {ep.ljust(width)}  {n:8d} rows")
        for k, v in info["properties"].items():
            lines.append(f"  {k}: {v}")
    return "\n".join(lines)
