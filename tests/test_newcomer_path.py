"""docs/ARCHITECTURE.md's "Where a new thing goes": each kind of addition costs one module
plus its test, and every other place it must touch is named there and checked here.

- a plant: its name in ``plants.PlantName``, its factory in ``plants.PLANTS``, the
  ``[perturbation]`` keys it applies in ``plants.APPLIES``, its paragraph in
  docs/guide/plants.md, its module in docs/reference/plants.md, a test naming its class;
- a recorder: opened in ``recording/session.py`` (``RecordingSession``); a test reads
  the file it writes (a viewer: a test names it);
- a measurement of a run: its summary.json key in docs/guide/running.md's key list;
- a law: ``tests/test_laws_registry.py`` checks its places (the registry, a test or a
  bundled scenario naming its kind, the generated law table).

The code is read with ``ast`` (no run), so the checks cost nothing and cannot be fooled by
an import that happens to work.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import get_args

from test_architecture import MODULES, PLANT_CLASSES

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TESTS = sorted(
    p for p in (ROOT / "tests").glob("test_*.py")
    if p.name not in ("test_architecture.py", "test_newcomer_path.py")
)  # fmt: skip


def _tests_naming(word: str) -> list[str]:
    pattern = re.compile(rf"\b{re.escape(word)}\b")
    return [p.name for p in TESTS if pattern.search(p.read_text())]


def _classes(prefix: str) -> dict[str, str]:
    """Class name -> module, for the classes of the modules under ``prefix``."""
    out = {}
    for name, path in MODULES.items():
        if name == prefix or name.startswith(prefix + "."):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ClassDef):
                    out[node.name] = name
    return out


def test_every_plant_has_its_name_factory_perturbations_docs_and_test():
    from nhmm.plants import APPLIES, PLANTS, PlantName

    names = set(get_args(PlantName))
    assert set(PLANTS) == names and set(APPLIES) == names
    guide = (DOCS / "guide" / "plants.md").read_text()
    missing_guide = [n for n in sorted(names) if f"**`{n}`**" not in guide]
    assert missing_guide == [], f"docs/guide/plants.md has no paragraph for {missing_guide}"
    reference = (DOCS / "reference" / "plants.md").read_text()
    documented = set(re.findall(r"^::: (nhmm\.plants\.[\w.]+)", reference, re.MULTILINE))
    classes = _classes("nhmm.plants")
    undocumented, untested = [], []
    for cls in sorted(PLANT_CLASSES - {"Plant"}):
        module = classes[cls]
        parts = module.split(".")
        above = {".".join(parts[:i]) for i in range(3, len(parts) + 1)}  # below nhmm.plants
        if not above & documented:
            undocumented.append(f"{cls} ({module})")
        plant = next((n for n in names if cls.lower() == f"{n}plant"), None)
        runs_it = plant is not None and any(f'plant="{plant}"' in p.read_text() for p in TESTS)
        if not (_tests_naming(cls) or runs_it):
            untested.append(cls)
    assert undocumented == [], f"not in docs/reference/plants.md: {undocumented}"
    assert untested == [], f"no test names {untested}"


def test_every_recorder_is_opened_by_the_session_and_tested():
    """A recorder: a class of ``nhmm.recording`` with ``write`` and ``close`` (the
    ``Recorder`` protocol of ``writer_thread``), but the session and the thread that
    carry them."""
    carriers = {"Recorder", "RecordingSession", "WriterThread"}
    recorders = []
    for name, path in MODULES.items():
        if name.startswith("nhmm.recording."):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ClassDef) and node.name not in carriers:
                    methods = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
                    if {"write", "close"} <= methods:
                        recorders.append(node.name)
    assert {"McapRecorder", "RerunRecorder"} <= set(recorders)
    session = MODULES["nhmm.recording.session"].read_text()
    assert [r for r in recorders if r not in session] == [], "not opened by RecordingSession"
    # a file's recorder (recording/<format>_writer.py): a test reads the file the session
    # has it write; another (a viewer): a test names it or its module
    files = set(re.findall(r'"(run\.\w+)"', session))
    assert {"run.mcap", "run.rrd"} <= files
    assert [f for f in sorted(files) if not _tests_naming(f)] == [], "no test reads them"
    modules = _classes("nhmm.recording")
    untested = [
        r for r in recorders
        if not modules[r].endswith("_writer")
        and not (_tests_naming(r) or _tests_naming(modules[r].rpartition(".")[2]))
    ]  # fmt: skip
    assert sorted(untested) == sorted(UNTESTED_RECORDERS), (
        f"no test names {sorted(set(untested) - set(UNTESTED_RECORDERS))} or its module; "
        f"listed as untested but tested: {sorted(set(UNTESTED_RECORDERS) - set(untested))}"
    )


UNTESTED_RECORDERS = {
    "MujocoView": "MuJoCo's viewer needs a display and a GL context; tests/test_live_view.py "
    "checks only that it refuses to start without one",
}
"""Recorders no test exercises, each with its reason (a stale entry fails the test)."""


def _keys_assigned(path: Path, target: str, function: str | None = None) -> set[str]:
    """The string keys of ``target[...] = ...`` (and of the dict literal assigned to
    ``target``) in ``path`` (in ``function`` only, if given)."""
    tree = ast.parse(path.read_text())
    if function is not None:
        tree = next(
            n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == function
        )
    keys = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                if (
                    isinstance(t, ast.Subscript)
                    and ast.unparse(t.value) == target
                    and isinstance(t.slice, ast.Constant)
                    and isinstance(t.slice.value, str)
                ):
                    keys.add(t.slice.value)
                if isinstance(t, ast.Name) and t.id == target and isinstance(node.value, ast.Dict):
                    keys |= {k.value for k in node.value.keys if isinstance(k, ast.Constant)}
    return keys


def test_every_summary_key_is_in_the_running_guide():
    """summary.json's keys: ``metrics.summarize``'s, the run's ``extra`` (``run.py``,
    merged into the summary) and what ``outputs`` adds; each named in
    docs/guide/running.md."""
    keys = _keys_assigned(MODULES["nhmm.metrics"], "out", "summarize")
    keys |= _keys_assigned(MODULES["nhmm.run"], "extra")
    keys |= _keys_assigned(MODULES["nhmm.outputs"], "summary")
    assert {"status", "errors", "slip", "drift", "recordings"} <= keys
    guide = (DOCS / "guide" / "running.md").read_text()
    missing = sorted(k for k in keys if f"`{k}`" not in guide)
    assert missing == [], f"summary.json keys not in docs/guide/running.md: {missing}"
