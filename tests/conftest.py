"""Shared helpers: finite differences and scenario builders."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def sigint_as_at_a_terminal() -> None:
    """``preexec_fn`` for a child a test interrupts with SIGINT: the signal's default
    action, as a command typed at a terminal has. A suite started in the background (``make
    test &``, ``nohup``) has SIGINT ignored, children inherit that, and Python then installs
    no KeyboardInterrupt handler: the child would never see the test's Ctrl-C."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def central_diff(f: Callable[[float], Sequence[float]], h: float = 1e-6) -> np.ndarray:
    """d/ds f(s) at s = 0 by central differences (error O(h²) + O(eps/h))."""
    return (np.asarray(f(h)) - np.asarray(f(-h))) / (2 * h)


def base_scenario(**over: Any) -> dict[str, Any]:
    """A small valid scenario dict (platform Astolfi, 2 s); keys in ``over`` replace it."""
    data: dict[str, Any] = {
        "version": 1,
        "name": "unit",
        "duration": 2.0,
        "robot": {"a2": 1.0, "a3": 1.0},
        "integration": {"dt": 0.001},
        "platform": {
            "start": [1.0, 1.0, 1.0],
            "controller": {"kind": "astolfi", "k": 1.0},
        },
    }
    data.update(over)
    return data


def random_config(rng: np.random.Generator, *, xy: float, joints: float) -> np.ndarray:
    """A random admissible configuration q (8,): |x|, |y|, |θ| < xy, |θ1..3| < joints."""
    q = np.zeros(8)
    q[:3] = rng.uniform(-xy, xy, 3)
    q[3:6] = rng.uniform(-joints, joints, 3)
    q[6], q[7] = rng.uniform(-3, 3, 2)
    return q


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)


# Rerun's usage analytics stay off in tests and CI.
os.environ["RERUN_TELEMETRY_ENABLED"] = "false"


@pytest.fixture
def compiled_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """The compiled path on, for a test whose subject it is, whatever ``NHMM_COMPILED``
    the suite runs under (``make test-fp`` runs the whole suite once with 0: every other
    test then takes the reference path, these still test the compiled one)."""
    monkeypatch.setenv("NHMM_COMPILED", "1")
