"""What a recorded run keeps out of its memory, and that keeping it out changes nothing else.

Each check runs in a fresh interpreter: whether a module is imported is a property of
the whole process, and this test session has imported most of them already.
"""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _fresh(code: str) -> dict:
    """Run ``code`` in a fresh interpreter; it prints one JSON object, returned."""
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_recorded_run_does_not_import_pandas(tmp_path):
    """pyarrow imports pandas at its first conversion of a Python list (Rerun's columns)
    only to ask whether the list is a pandas object; a recording (MCAP and Rerun, the
    blueprint included) is written without it."""
    pytest.importorskip("pandas")
    got = _fresh(f"""
        import json, sys
        from pathlib import Path
        from nhmm.run import simulate
        from nhmm.scenario import load_scenario
        sc = load_scenario("scenarios/paper_7_1_arm_ncs.toml")
        res = simulate(sc, plant="mujoco", duration=0.2, progress=False,
                       record_dir=Path({str(tmp_path)!r}))
        print(json.dumps({{"status": res.status, "pandas": "pandas" in sys.modules,
                          "rerun": "rerun" in sys.modules}}))
        """)
    assert got["rerun"], "the run did not record with Rerun: nothing was tested"
    assert not got["pandas"]
    assert (tmp_path / "run.rrd").stat().st_size > 0


def test_pandas_objects_convert_as_before_after_a_recording():
    """After the recorder closes, pyarrow sees pandas objects as such again: a Series with
    an index that is not 0..n-1 converts by its values (as a sequence it would be indexed
    by label and fail), a categorical keeps its dictionary type."""
    pytest.importorskip("pandas")
    got = _fresh("""
        import json, sys
        from nhmm.recording.lean_rerun import import_rerun, restore_pandas_check
        import_rerun()
        import pyarrow as pa
        during = "pandas" in sys.modules
        pa.array([1.0, 2.0])
        after_list = "pandas" in sys.modules
        restore_pandas_check()
        import pandas as pd
        values = pa.array(pd.Series([1.5, 2.5], index=[5, 6])).to_pylist()
        cat = str(pa.array(pd.Series(["a", "b"], dtype="category")).type)
        print(json.dumps({"during": during, "after_list": after_list, "values": values,
                          "cat": cat}))
        """)
    assert not got["during"] and not got["after_list"]
    assert got["values"] == [1.5, 2.5]
    assert got["cat"].startswith("dictionary<")


def test_importing_nhmm_does_not_import_matplotlib():
    """Matplotlib (about 40 MiB) loads when nhmm first draws, not with the package: a
    process that only simulates, a study's worker, never pays for it."""
    got = _fresh("""
        import json, sys
        import nhmm, nhmm.cli, nhmm.run_batch, nhmm.study.jobs
        mpl = sorted(m for m in sys.modules if m.startswith("matplotlib"))
        print(json.dumps({"matplotlib": mpl}))
        """)
    assert got["matplotlib"] == []


def test_figures_are_drawn_on_agg_unless_pyplot_already_draws_elsewhere():
    """nhmm draws headless (Agg) as it always did; a process whose pyplot already drew on
    another backend keeps it (a switch would close the user's figures)."""
    got = _fresh("""
        import json
        import matplotlib
        from nhmm.plots import pyplot
        first = str(pyplot().get_backend()).lower()
        matplotlib.use("svg")
        pyplot().figure()
        kept = str(pyplot().get_backend()).lower()
        print(json.dumps({"first": first, "kept": kept}))
        """)
    assert got == {"first": "agg", "kept": "svg"}
