"""Where a recorded run's memory goes: RSS at each phase of a 10 s 7.1 NCS run on mujoco.

Run in a fresh process (``python benchmarks/memory_phases.py [SECONDS] [--tracemalloc]``);
prints one JSON object. The phases, in order: the interpreter; ``import nhmm.run``
(NumPy, MuJoCo, pydantic, the package); ``import numba`` (and llvmlite); each kernel
module loaded from numba's cache (:func:`nhmm.compiled.load`); the plant built (model
compiled and settled); the recording session open (Rerun and MCAP writers); the run's
end (session closed). For each: the resident set (``VmRSS``) and its peak so far
(``VmHWM``) [MiB], from ``/proc/self/status`` (Linux). ``--tracemalloc`` adds what Python's
allocator holds at the end and its peak, the largest by file: memory that numba, LLVM,
MuJoCo or Rerun allocate in C/C++/Rust is in RSS only, so RSS minus the traced heap is
their share. Tracing slows the run and adds its own bookkeeping to RSS: the RSS figures
are taken without it (run twice).
"""

from __future__ import annotations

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


def status_mib() -> dict[str, float]:
    """VmRSS and VmHWM of this process [MiB]."""
    out = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            out[key] = int(value.split()[0]) / 1024.0
    return out


def measure(seconds: float = 10.0, trace: bool = False) -> dict[str, Any]:
    """The phases' RSS (module doc) of one recorded run of ``seconds`` simulated."""
    phases: list[dict[str, Any]] = []

    def mark(name: str) -> None:
        phases.append({"phase": name, **status_mib(), "t_s": time.perf_counter() - t0})

    t0 = time.perf_counter()
    if trace:
        import tracemalloc

        tracemalloc.start(1)
    mark("interpreter")
    import nhmm.run as run_mod

    mark("import nhmm.run")
    import numba  # noqa: F401

    mark("import numba")
    from nhmm.compiled import load

    for name in KERNEL_MODULES:
        assert load(name) is not None, name
        mark(f"loaded {name.rsplit('.', 2)[-2]}.{name.rsplit('.', 1)[-1]}")
    from nhmm.recording import session as session_mod
    from nhmm.scenario import load_scenario

    make_plant, session_init = run_mod.make_plant, session_mod.RecordingSession.__init__

    def plant_marked(*a: Any, **k: Any) -> Any:
        out = make_plant(*a, **k)
        mark("plant built (model compiled, settled)")
        return out

    def session_marked(self: Any, *a: Any, **k: Any) -> None:
        session_init(self, *a, **k)
        mark("recording session open")

    run_mod.make_plant = plant_marked  # type: ignore[assignment]
    session_mod.RecordingSession.__init__ = session_marked  # type: ignore[method-assign]
    sc = load_scenario(ROOT / "scenarios" / "paper_7_1_arm_ncs.toml")
    with tempfile.TemporaryDirectory() as tmp:
        res = run_mod.simulate(
            sc, plant="mujoco", duration=seconds, progress=False, record_dir=Path(tmp)
        )
        mark("run ended (session closed)")
        files = {p.name: p.stat().st_size / 2**20 for p in Path(tmp).iterdir()}
    out: dict[str, Any] = {
        "seconds": seconds,
        "status": res.status,
        "phases": phases,
        "files_mib": files,
    }
    if trace:
        import tracemalloc

        current, peak = tracemalloc.get_traced_memory()
        snap = tracemalloc.take_snapshot().statistics("filename")
        out["traced_mib"] = {"current": current / 2**20, "peak": peak / 2**20}
        out["traced_top_mib"] = {
            str(s.traceback[0].filename).split("site-packages/")[-1]: s.size / 2**20
            for s in snap[:12]
        }
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--tracemalloc"]
    print(json.dumps(measure(float(args[0]) if args else 10.0, "--tracemalloc" in sys.argv)))
