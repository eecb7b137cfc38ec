"""Every script in ``examples/`` runs (the docs' gallery lists them all).

Each example takes the simulated duration [s] as its first argument (see
``docs/examples.md``); here a short one, in a temporary working folder, so that what an
example writes by default (``recordings/...``) lands there.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
SHORT_S = "0.2"  # long enough for a compare to have a few logged samples
WRITES = {"open_loop_vs_feedback.py": ["recordings/open_loop_vs_feedback/errors_arm.png"]}
"""Figures an example writes by default, relative to its working folder."""


def test_there_are_examples():
    assert EXAMPLES


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", RERUN_TELEMETRY_ENABLED="false")
    proc = subprocess.run(
        [sys.executable, str(script), SHORT_S],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip(), "an example prints what it shows"
    for png in WRITES.get(script.name, ()):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG", png
