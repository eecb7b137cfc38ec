"""Peak memory of a recorded run with and without session 12's two changes, and where it goes.

``python benchmarks/memory_variants.py runs VARIANTS N [S]``: N interleaved rounds of
``nhmm run paper_7_1_arm_ncs --plant mujoco --duration S --out TMP`` (S = 10), one fresh
process per run, in each of the comma-separated VARIANTS:

- ``old``: one process, numba's own cache loading (both changes switched off);
- ``lean``: one process, nhmm's kernels loaded without numba's registries
  (:mod:`nhmm.lean_numba`);
- ``iso``: the simulations in a child process (:mod:`nhmm.isolation`), numba's loading;
- ``new``: both (what ``nhmm run`` does).

Per run: ``maxrss``, the command's ``ru_maxrss`` from ``os.wait4`` (its own peak or its
waited-for child's, whichever is larger, as ``benchmarks/scale.py memory`` reads it) and
``at_once``, the largest, over samples every 50 ms, of the process tree's private memory
plus the largest process's shared memory (pages shared by parent and child counted once)
[MiB]; then the median and range per variant.

``python benchmarks/memory_variants.py kernels lean|plain``: RSS after ``import numba`` and
after each kernel module loads from numba's cache (warm it first: one run).

``python benchmarks/memory_variants.py phases``: RSS, its peak, anonymous / file-backed,
per process at the phases of a 10 s ``nhmm run ... --quiet`` (a Markdown table on stderr).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

RUN = """
import sys
v = sys.argv[1]
import nhmm.isolation, nhmm.lean_numba
if v in ("old", "lean"):
    nhmm.isolation.available = lambda: False
if v in ("old", "iso"):
    nhmm.lean_numba.install = lambda *a, **k: False
from nhmm.cli import main
sys.exit(main(["run", "paper_7_1_arm_ncs", "--plant", "mujoco", "--duration", sys.argv[2],
               "--out", sys.argv[3]]))
"""
KERNELS = (
    "nhmm.control.kernels",
    "nhmm.plants.mujoco.compiled.kernels",
    "nhmm.plants.mujoco.native.loop",
    "nhmm.plants.kinematic_native",
)


def _tree(pid: int) -> list[int]:
    """``pid`` and its descendants."""
    out = [pid]
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as f:
                for child in f.read().split():
                    out += _tree(int(child))
    except OSError:
        pass
    return out


def _rollup(pid: int) -> tuple[float, float]:
    """(Rss, private) [MiB] of ``pid`` from ``/proc/PID/smaps_rollup``; zeros if it ended."""
    got: dict[str, float] = {}
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                part = line.split()
                if part[0] in ("Rss:", "Private_Clean:", "Private_Dirty:"):
                    got[part[0]] = int(part[1]) / 1024
    except OSError:
        return 0.0, 0.0
    return got.get("Rss:", 0.0), got.get("Private_Clean:", 0.0) + got.get("Private_Dirty:", 0.0)


def one_run(variant: str, seconds: str) -> dict[str, Any]:
    """One run of ``variant`` (module doc): its peak figures and whether its files are there."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.Popen(
            [sys.executable, "-c", RUN, variant, seconds, tmp],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        at_once = 0.0
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            rolls = [_rollup(p) for p in _tree(proc.pid)]
            if rolls:
                shared = max(rss - private for rss, private in rolls)
                at_once = max(at_once, sum(private for _, private in rolls) + shared)
            time.sleep(0.05)
        files = ("summary.json", "arrays.npz", "run.rrd", "run.mcap")
        ok = all(os.path.exists(os.path.join(tmp, f)) for f in files)
    return {
        "variant": variant,
        "rc": os.waitstatus_to_exitcode(status),
        "maxrss": round(usage.ru_maxrss / 1024, 1),
        "at_once": round(at_once, 1),
        "files": ok,
    }


def runs(variants: list[str], rounds: int, seconds: str) -> None:
    """Interleaved rounds (module doc); one JSON line per run, then the medians."""
    got = []
    for _ in range(rounds):
        for v in variants:
            got.append(one_run(v, seconds))
            print(json.dumps(got[-1]), flush=True)
    for v in variants:
        for key in ("maxrss", "at_once"):
            xs = [r[key] for r in got if r["variant"] == v]
            print(f"{v} {key}: median {statistics.median(xs)} ({min(xs)}-{max(xs)}), n={len(xs)}")


def _status() -> dict[str, int]:
    """VmRSS, VmHWM, RssAnon, RssFile [MiB] of this process."""
    out = {}
    with open("/proc/self/status") as f:
        for line in f:
            key = line.split(":")[0]
            if key in ("VmRSS", "VmHWM", "RssAnon", "RssFile"):
                out[key] = round(int(line.split()[1]) / 1024)
    return out


def kernels(lean: bool) -> None:
    """RSS after ``import numba`` and after each kernel module loads (module doc)."""
    import nhmm  # noqa: F401

    out = {"nhmm": _status()["VmRSS"]}
    import numba  # noqa: F401

    out["numba"] = _status()["VmRSS"]
    if lean:
        from nhmm.lean_numba import install

        install()
    from nhmm import compiled

    for name in KERNELS:
        compiled.load(name)
        out[name.replace("nhmm.", "")] = _status()["VmRSS"]
    print(json.dumps({"lean": lean, **out, "registries": "numba.np.linalg" in sys.modules}))


def phases() -> None:
    """The per-process phase table of a 10 s ``nhmm run --quiet`` (module doc)."""
    import nhmm.cli
    import nhmm.isolation
    import nhmm.metrics
    import nhmm.outputs
    import nhmm.plots
    import nhmm.run

    parent = os.getpid()

    def say(phase: str) -> None:
        s = _status()
        who = "parent" if os.getpid() == parent else "child"
        row = f"| {who} | {phase} | {s['VmRSS']} | {s['VmHWM']} | {s['RssAnon']} / {s['RssFile']} |"
        print(row, file=sys.stderr, flush=True)

    def wrap(module: Any, name: str, label: str, before: str | None = None) -> None:
        fn = getattr(module, name)

        def wrapped(*args: Any, **kwargs: Any) -> Any:
            if before:
                say(before)
            result = fn(*args, **kwargs)
            say(label)
            return result

        setattr(module, name, wrapped)

    say("import nhmm.cli")
    wrap(nhmm.isolation, "_send", "both results sent", before="forked")
    wrap(nhmm.run, "simulate", "a simulation done (the run, then the twin)")
    wrap(nhmm.metrics, "summarize", "summary", before="result received (child ended)")
    wrap(nhmm.metrics, "drift", "drift to the twin")
    wrap(nhmm.outputs, "save_arrays", "arrays.npz")
    wrap(nhmm.plots, "plot_run", "plots")
    with tempfile.TemporaryDirectory() as tmp:
        args = ["run", "paper_7_1_arm_ncs", "--plant", "mujoco", "--duration", "10"]
        nhmm.cli.main([*args, "--out", tmp, "--quiet"])


if __name__ == "__main__":
    what, rest = (sys.argv[1], sys.argv[2:]) if len(sys.argv) > 1 else ("", [])
    if what == "runs" and len(rest) >= 2:
        runs(rest[0].split(","), int(rest[1]), rest[2] if len(rest) > 2 else "10")
    elif what == "kernels" and rest in (["lean"], ["plain"]):
        kernels(rest == ["lean"])
    elif what == "phases":
        phases()
    else:
        sys.exit(
            "usage: benchmarks/memory_variants.py runs old,lean,iso,new N [S] | "
            "kernels lean|plain | phases"
        )
