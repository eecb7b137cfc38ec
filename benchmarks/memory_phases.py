"""Where a recorded run's memory goes: the resident set after each phase of what ``nhmm run
paper_7_1_arm_ncs --plant mujoco --duration SECONDS --out DIR`` does.

Run in a fresh process (``python benchmarks/memory_phases.py [SECONDS] [--tracemalloc]``);
prints one JSON object. It runs :func:`nhmm.outputs.run_to_folder`, the CLI's own call
(MCAP, Rerun, the kinematic twin, summary.json, arrays.npz, the plots), after loading the
numba side one piece at a time, so that its fixed cost and each kernel module's own are
apart:

- ``import nhmm`` (NumPy, pydantic, Matplotlib through ``nhmm.comparison``);
- ``import numba`` (llvmlite's LLVM library loaded);
- numba's CPU target: its code generator and LLVM target machine, then its typing and
  lowering registries (which import ``scipy.linalg``, numba's BLAS check) — what the first
  kernel call of a process pays, whatever the kernel;
- each kernel module loaded from numba's cache (:func:`nhmm.compiled.load`);
- the run's own phases: controller, plant (model compiled and settled), recorders open
  (Rerun and pyarrow imported, the MCAP and Rerun writers with the scene and blueprint),
  the loop (kernels a first call loads, the log, the recorders' buffers), recorders
  closed, summary, kinematic twin, drift, arrays.npz, plots.

For each phase: ``VmRSS``, its peak so far ``VmHWM``, and RSS split into ``RssAnon``
(heap and other anonymous memory, which only the process frees) and ``RssFile`` (pages of
mapped files, libraries' code mostly: clean, shared by every process that maps the same
file, e.g. a study's workers) [MiB], from ``/proc/self/status`` (Linux); ``mapped_mib``:
the run's end by mapping (the largest libraries). ``--tracemalloc`` adds what Python's
allocator holds at the end, its peak and the largest by package (:func:`_package_of`;
a slow run: use 1 s):
memory that numba, LLVM, MuJoCo or Rerun allocate in C/C++/Rust is in RSS only.
"""

from __future__ import annotations

import collections
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
KERNEL_MODULES = (
    "nhmm.control.kernels",
    "nhmm.plants.mujoco.compiled.kernels",
    "nhmm.plants.mujoco.native.loop",
)
STATUS_KEYS = ("VmRSS", "VmHWM", "RssAnon", "RssFile")
TRACE_FRAMES = 16
"""Frames ``--tracemalloc`` keeps per allocation: enough to reach the package's own code
from inside the import machinery."""


def _package_of(traceback: Any) -> str:
    """The package whose code made (or imported what made) an allocation: the most recent
    frame in ``site-packages/<package>`` or in nhmm; else the standard library."""
    for frame in reversed(list(traceback)):  # most recent first
        path = str(frame.filename)
        if "site-packages/" in path:
            return path.split("site-packages/")[1].split("/")[0]
        if "/nhmm/" in path:
            return "nhmm"
    return "stdlib, frozen"


def status_mib() -> dict[str, float]:
    """``STATUS_KEYS`` of this process [MiB]."""
    out = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in STATUS_KEYS:
            out[key] = int(value.split()[0]) / 1024.0
    return out


def mapped_mib(top: int = 12) -> dict[str, float]:
    """Resident memory by mapping [MiB], the ``top`` largest: ``[heap]``, ``[anon]`` (other
    anonymous memory) and files, named by their package (``site-packages/<package>``).
    """
    out: collections.Counter[str] = collections.Counter()
    name = "[anon]"
    for line in Path("/proc/self/smaps").read_text().splitlines():
        head = line.split()
        if head and "-" in head[0] and not head[0].endswith(":"):
            path = head[5] if len(head) > 5 else "[anon]"
            tail = path.split("site-packages/")[-1]
            name = tail if tail.startswith("[") else tail.split("/")[0] or path
        elif head and head[0] == "Rss:":
            out[name] += int(head[1]) / 1024.0
    return {k: round(v, 1) for k, v in out.most_common(top)}


def _wrap(owner: Any, attr: str, after: str, mark: Any, before: str | None = None) -> None:
    """Call ``mark(after)`` when ``owner.attr`` returns (and ``mark(before)`` when called)."""
    inner = getattr(owner, attr)

    def marked(*a: Any, **k: Any) -> Any:
        if before:
            mark(before)
        out = inner(*a, **k)
        mark(after)
        return out

    setattr(owner, attr, marked)


def measure(seconds: float = 10.0, trace: bool = False) -> dict[str, Any]:
    """The phases' memory (module doc) of one recorded run of ``seconds`` simulated."""
    phases: list[dict[str, Any]] = []
    t0 = time.perf_counter()

    def mark(name: str) -> None:
        phases.append({"phase": name, **status_mib(), "t_s": time.perf_counter() - t0})

    if trace:
        import tracemalloc

        tracemalloc.start(TRACE_FRAMES)
    mark("interpreter")
    import nhmm  # noqa: F401
    import nhmm.outputs as outputs

    mark("import nhmm")
    import numba  # noqa: F401

    mark("import numba")
    from numba.core.registry import cpu_target

    ctx = cpu_target.target_context
    mark("numba CPU target: code generator")
    cpu_target.typing_context.refresh()
    ctx.refresh()
    mark("numba CPU target: typing and lowering registries")
    from nhmm.compiled import load

    for name in KERNEL_MODULES:
        assert load(name) is not None, name
        mark(f"loaded {name.rsplit('.', 2)[-2]}.{name.rsplit('.', 1)[-1]}")
    import nhmm.metrics as metrics
    import nhmm.plots as plots
    import nhmm.run as run_mod
    from nhmm.recording import mcap_writer, rerun_writer
    from nhmm.recording import session as session_mod

    seen: set[str] = set()

    def once(label: str) -> None:  # a twin's controller and plant: not a phase
        if label not in seen:
            seen.add(label)
            mark(label)

    runs = iter(("run returned (simulate)", "kinematic twin run"))
    _wrap(run_mod, "build_controller", "controller built", once)
    _wrap(run_mod, "make_plant", "plant built (model compiled, settled)", once)
    _wrap(run_mod, "simulate", "", lambda _: mark(next(runs, "simulate")))
    if hasattr(rerun_writer, "import_rerun"):  # (before it, the writer imported rerun itself)
        _wrap(rerun_writer, "import_rerun", "recorders: rerun and pyarrow imported", mark)
    _wrap(mcap_writer.McapRecorder, "__init__", "recorders: MCAP writer open", mark)
    _wrap(rerun_writer.RerunRecorder, "__init__", "recorders: Rerun writer open", mark)
    _wrap(session_mod.RecordingSession, "__init__", "recorders open", mark)
    _wrap(session_mod.RecordingSession, "close", "recorders closed", mark, "run loop done")
    _wrap(metrics, "summarize", "summary", once)
    _wrap(metrics, "drift", "drift to the twin", mark)
    _wrap(outputs, "save_arrays", "arrays.npz", mark)
    _wrap(plots, "plot_run", "plots", mark)
    with tempfile.TemporaryDirectory() as tmp:
        got = outputs.run_to_folder(
            "paper_7_1_arm_ncs", plant="mujoco", duration=seconds, out_dir=tmp, progress=False
        )
        mark("run_to_folder returned")
        files = {p.name: p.stat().st_size / 2**20 for p in Path(tmp).iterdir()}
    out: dict[str, Any] = {
        "seconds": seconds,
        "status": got.summary["status"],
        "phases": phases,
        "mapped_mib": mapped_mib(),
        "files_mib": files,
        "pandas_imported": "pandas" in sys.modules,
    }
    if trace:
        import tracemalloc

        current, peak = tracemalloc.get_traced_memory()
        by_pkg: collections.Counter[str] = collections.Counter()
        for s in tracemalloc.take_snapshot().statistics("traceback"):
            by_pkg[_package_of(s.traceback)] += s.size
        out["traced_mib"] = {"current": current / 2**20, "peak": peak / 2**20}
        out["traced_top_mib"] = {k: v / 2**20 for k, v in by_pkg.most_common(12)}
    return out


def table(got: dict[str, Any]) -> str:
    """The phases as a Markdown table (docs/performance.md's)."""
    rows = ["| phase | RSS | added | anon | file |", "|---|---|---|---|---|"]
    prev = None
    for p in got["phases"]:
        add = "" if prev is None else f"{p['VmRSS'] - prev:+.0f}"
        rows.append(
            f"| {p['phase']} | {p['VmRSS']:.0f} | {add} | {p['RssAnon']:.0f} | {p['RssFile']:.0f} |"
        )
        prev = p["VmRSS"]
    return "\n".join(rows)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    result = measure(float(args[0]) if args else 10.0, "--tracemalloc" in sys.argv)
    print(table(result) if "--table" in sys.argv else json.dumps(result))
