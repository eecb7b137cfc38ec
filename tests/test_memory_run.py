"""What keeps a recorded run's memory down (session 12), and that it changes no result.

- ``import nhmm.cli`` loads none of the libraries a run needs only when it runs;
- nhmm's cached kernels load without numba's compiler registries (:mod:`nhmm.lean_numba`);
- ``nhmm run`` simulates in a child process and draws in its parent
  (:mod:`nhmm.isolation`): the same files, bit for bit the same arrays, and the parent
  never loads numba or Rerun.

Each check runs in a fresh interpreter: whether a module is imported is a property of the
whole process, and this test session has imported most of them already.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import sigint_as_at_a_terminal
from nhmm.recording.inspect import inspect_mcap, inspect_rrd
from test_memory import _fresh

ROOT = Path(__file__).resolve().parents[1]
RUN_ONLY = ("numba", "llvmlite", "scipy", "pyarrow", "rerun", "matplotlib", "pandas", "dask")
RUN_ONLY += ("mujoco", "mcap", "PIL")
"""Top-level packages a run loads when it needs them (simulating, recording, drawing)."""


def test_importing_the_cli_loads_no_library_of_the_run():
    """``import nhmm`` and ``nhmm.cli`` (what ``nhmm --help``, ``nhmm list`` pay) load no
    numba, SciPy, pyarrow, Rerun, Matplotlib, pandas, dask, MuJoCo, mcap or PIL."""
    got = _fresh(f"""
        import json, sys
        import nhmm, nhmm.cli, nhmm.outputs, nhmm.plots, nhmm.isolation, nhmm.lean_numba
        top = sorted({{m.split(".")[0] for m in sys.modules}} & set({RUN_ONLY!r}))
        print(json.dumps({{"loaded": top}}))
        """)
    assert got["loaded"] == []


PROBE = """
import math
import numpy as np
from numba import njit


@njit(cache=True)
def energy(x):
    s = 0.0
    for i in range(x.shape[0]):
        s += math.sin(x[i]) ** 2
    return s
"""


def _probe(tmp_path: Path, lean: bool) -> dict:
    """Call the probe's cached kernel in a fresh interpreter (numba's cache in tmp_path)."""
    return _fresh(f"""
        import json, os, sys
        os.environ["NUMBA_CACHE_DIR"] = {str(tmp_path / "cache")!r}
        sys.path.insert(0, {str(tmp_path)!r})
        import numpy as np
        from nhmm.lean_numba import install
        if {lean!r}:
            assert install(lambda module: module == "leanprobe")
        import leanprobe
        value = leanprobe.energy(np.linspace(0.0, 3.0, 7))
        st = leanprobe.energy.stats
        print(json.dumps({{"value": value, "hits": sum(st.cache_hits.values()),
                          "misses": sum(st.cache_misses.values()),
                          "registries": "numba.np.linalg" in sys.modules,
                          "scipy_linalg": "scipy.linalg" in sys.modules}}))
        """)


def test_cached_kernels_load_without_numbas_compiler_registries(tmp_path):
    """A kernel not in the cache compiles as before (numba's compiler loads its registries
    itself); loaded from the cache it gives the same value without them (nor
    ``scipy.linalg``), where numba's own loading imports them."""
    pytest.importorskip("numba")
    (tmp_path / "leanprobe.py").write_text(PROBE)
    exact = float(np.sum(np.sin(np.linspace(0.0, 3.0, 7)) ** 2))
    compiled = _probe(tmp_path, lean=True)
    assert compiled["misses"] == 1 and compiled["registries"]
    lean = _probe(tmp_path, lean=True)
    assert lean["hits"] == 1 and lean["misses"] == 0
    assert not lean["registries"] and not lean["scipy_linalg"]
    plain = _probe(tmp_path, lean=False)  # the test can fail: numba's loading imports them
    assert plain["hits"] == 1 and plain["registries"]
    for got in (compiled, lean, plain):  # the same machine code: the same bits
        assert got["value"] == pytest.approx(exact, rel=1e-15) == lean["value"]


CHILD = """
import json, os, sys, time
from nhmm.errors import ScenarioError
from nhmm.isolation import available, in_child

def imports():
    import xml.dom.minidom  # noqa: F401
    return os.getpid()

def fails():
    raise ScenarioError("scenario.toml: key 'x' = 3 (allowed: 1..2)")

def waits():
    open(sys.argv[1], "w").write(str(os.getpid()))
    try:
        time.sleep(120)
    except KeyboardInterrupt:
        return "interrupted"
    return "slept"

out = {"available": available(), "parent": os.getpid()}
out["child"] = in_child(imports)
out["minidom_here"] = "xml.dom.minidom" in sys.modules
try:
    in_child(fails)
except ScenarioError as err:
    out["raised"] = str(err)
try:
    in_child(lambda: lambda: 0)  # a result that does not pickle
except RuntimeError as err:
    out["unpicklable"] = str(err)
if len(sys.argv) > 1:
    out["waited"] = in_child(waits)
print(json.dumps(out), flush=True)
"""


def test_in_child_hands_back_results_and_errors_from_another_process():
    """The result comes from another process, what it imported is not imported here, an
    nhmm error arrives with its type and text, a result that does not pickle is an error
    (not a hang)."""
    got = _fresh(CHILD)
    assert got["available"]
    assert got["child"] != got["parent"]
    assert not got["minidom_here"]
    assert got["raised"] == "scenario.toml: key 'x' = 3 (allowed: 1..2)"
    assert "without handing back its result" in got["unpicklable"]


def _start_waiting(tmp_path: Path) -> tuple[subprocess.Popen, int]:
    """A parent whose child sleeps until Ctrl-C; (the parent, the child's pid)."""
    pidfile = tmp_path / "child.pid"
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(pidfile)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        text=True,
        preexec_fn=sigint_as_at_a_terminal,
    )
    t0 = time.monotonic()
    while not (pidfile.exists() and pidfile.read_text()):
        assert proc.poll() is None and time.monotonic() - t0 < 60, "the child did not start"
        time.sleep(0.05)
    return proc, int(pidfile.read_text())


def test_sigint_to_the_parent_reaches_the_child(tmp_path):
    """``kill -INT`` to the parent alone (not a terminal's Ctrl-C to the whole group):
    the child is interrupted as the one process of before would have been."""
    proc, _ = _start_waiting(tmp_path)
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0
    assert json.loads(out.strip().splitlines()[-1])["waited"] == "interrupted"


def test_a_killed_parent_leaves_no_child_running(tmp_path):
    """``kill -9`` of the parent ends the child too (no orphan run left going)."""
    proc, child = _start_waiting(tmp_path)
    proc.kill()
    proc.wait(timeout=60)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 30:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    raise AssertionError(f"child {child} still runs after its parent was killed")


RUN = """
import json, sys
from nhmm.cli import main
from nhmm.outputs import run_to_folder
out, mode = sys.argv[1], sys.argv[2]
if mode == "cli":
    rc = main(["run", "paper_7_1_arm_ncs", "--plant", "mujoco", "--duration", "0.3",
               "--out", out, "--quiet"])
else:
    rc = 0 if run_to_folder("paper_7_1_arm_ncs", plant="mujoco", duration=0.3, out_dir=out,
                            progress=False).summary else 1
top = sorted({m.split(".")[0] for m in sys.modules} & {"numba", "llvmlite", "rerun", "pyarrow"})
print(json.dumps({"rc": rc, "loaded": top}))
"""


def test_nhmm_run_in_a_child_writes_the_same_run(tmp_path):
    """``nhmm run`` (simulations in a child) and ``run_to_folder`` in one process: the
    same arrays bit for bit, the same summary but for wall times, complete recordings,
    the same plots; the parent that drew never loaded numba, LLVM, Rerun or pyarrow (it
    imports MuJoCo: building a law to evaluate the errors loads every bundled law's module,
    ``control.dynamic`` imports it)."""
    got = {}
    for mode in ("cli", "here"):
        out = subprocess.run(
            [sys.executable, "-c", RUN, str(tmp_path / mode), mode],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        assert out.returncode == 0, out.stderr[-3000:]
        got[mode] = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["cli"]["loaded"] == []
    assert got["here"]["loaded"] == ["llvmlite", "numba", "pyarrow", "rerun"]  # can fail
    a, b = (np.load(tmp_path / m / "arrays.npz") for m in ("cli", "here"))
    assert sorted(a.files) == sorted(b.files)
    for k in a.files:
        assert np.array_equal(a[k], b[k]), k
    sa, sb = (json.loads((tmp_path / m / "summary.json").read_text()) for m in ("cli", "here"))
    for s in (sa, sb):
        s.pop("wall_s")
    assert sa == sb
    assert sa["plots"] and all((tmp_path / "cli" / p).stat().st_size > 0 for p in sa["plots"])
    assert inspect_mcap(tmp_path / "cli" / "run.mcap")["complete"]
    rrd = [inspect_rrd(tmp_path / m / "run.rrd") for m in ("cli", "here")]
    for info in rrd:  # re-sent at each flush, which comes every 0.25 s of wall time
        for per_flush in ("/world/path", "/world/target"):
            assert info["entities"].pop(per_flush) >= 1
    assert rrd[0]["complete"] and rrd[0]["entities"] == rrd[1]["entities"]
