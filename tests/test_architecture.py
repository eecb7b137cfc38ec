"""The package's shape, as docs/ARCHITECTURE.md states it: no import cycle, layers, sizes.

The import graph is read from the source (``ast``), counting every import a
module can execute — at module level and inside functions (lazy imports make
a cycle harmless only until someone moves them) — but not those under
``if TYPE_CHECKING:``. Importing ``a.b.c`` also runs ``a/__init__`` and
``a/b/__init__``, so those are edges too.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "nhmm"
MAX_LINES = 300


def module_name(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in node.body:
                lines.update(range(sub.lineno, (sub.end_lineno or sub.lineno) + 1))
    return lines


def imports_of(name: str) -> set[str]:
    """The nhmm modules that importing ``name`` can import (see the module doc)."""
    path = MODULES[name]
    tree = ast.parse(path.read_text())
    skip = _type_checking_lines(tree)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            targets.add(base)
            targets.update(f"{base}.{a.name}" for a in node.names)
    # a module's own packages are initialized before it runs: no edge to them
    own = {".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 1)}
    out: set[str] = set()
    for t in targets:
        if not t.startswith("nhmm"):
            continue
        parts = t.split(".")
        for i in range(1, len(parts) + 1):  # the module and every package above it
            mod = ".".join(parts[:i])
            if mod in MODULES and mod != name and mod not in own:
                out.add(mod)
    return out


GRAPH = {name: imports_of(name) for name in MODULES}


def test_no_import_cycle():
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(GRAPH[m]):
            if state.get(n) == 1:
                cycle = [*stack[stack.index(n) :], n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


LAYERS = {
    # folder or module: the nhmm modules it must not import (docs/ARCHITECTURE.md)
    "nhmm.kinematics": ("nhmm.control", "nhmm.plants", "nhmm.recording", "nhmm.scenario"),
    "nhmm.control": ("nhmm.plants", "nhmm.recording", "nhmm.scenario", "nhmm.run"),
    "nhmm.plants": ("nhmm.recording", "nhmm.run", "nhmm.cli", "nhmm.scenario", "nhmm.metrics"),
    "nhmm.recording": ("nhmm.run", "nhmm.cli", "nhmm.metrics", "nhmm.comparison", "nhmm.outputs"),
    "nhmm.scenario": ("nhmm.run", "nhmm.controllers", "nhmm.recording", "nhmm.metrics"),
    "nhmm.metrics": ("nhmm.run", "nhmm.recording", "nhmm.plants", "nhmm.cli"),
    "nhmm.targets": ("nhmm.run", "nhmm.recording", "nhmm.plants", "nhmm.metrics"),
    "nhmm.geometry": ("nhmm.",),
    "nhmm.state": ("nhmm.",),
    "nhmm.errors": ("nhmm.",),
}


@pytest.mark.parametrize("layer", sorted(LAYERS))
def test_layers_import_only_downwards(layer):
    bad = []
    for m, deps in GRAPH.items():
        if m == layer or m.startswith(layer + "."):
            bad += [f"{m} -> {d}" for d in deps if d.startswith(LAYERS[layer])]
    assert bad == []


LONG_MODULES: dict[str, str] = {}
"""Modules allowed over MAX_LINES, each with its reason. Nothing else is exempt."""


def test_modules_are_short_or_listed_with_a_reason():
    """No module over MAX_LINES lines unless LONG_MODULES lists it with a reason; a listed
    module must still be long (a stale exemption is removed)."""
    long, stale = [], []
    for name, path in MODULES.items():
        n = len(path.read_text().splitlines())
        if n > MAX_LINES and name not in LONG_MODULES:
            long.append(f"{name}: {n} lines")
        if n <= MAX_LINES and name in LONG_MODULES:
            stale.append(f"{name}: {n} lines, listed as long")
    assert long == [] and stale == []
    assert set(LONG_MODULES) <= set(MODULES), set(LONG_MODULES) - set(MODULES)


def test_every_module_imports_on_its_own():
    """Each module imports in a fresh interpreter, alone (no order it silently relies on)."""
    code = (
        "import subprocess, sys\n"
        "bad = []\n"
        "for m in sys.argv[1:]:\n"
        "    r = subprocess.run([sys.executable, '-c', f'import {m}'], capture_output=True)\n"
        "    if r.returncode: bad.append((m, r.stderr.decode()[-300:]))\n"
        "print(bad)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code, *sorted(MODULES)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


PLANTS_PKG = "nhmm.plants"


def _plant_classes() -> set[str]:
    """The names of the plant classes: Plant and every class of ``nhmm.plants`` derived
    from one (read from the source, to any depth)."""
    bases: dict[str, set[str]] = {}
    for name, path in MODULES.items():
        if name == PLANTS_PKG or name.startswith(PLANTS_PKG + "."):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ClassDef):
                    bases[node.name] = {ast.unparse(b).rpartition(".")[2] for b in node.bases}
    found = {"Plant"}
    while True:
        more = {c for c, bs in bases.items() if bs & found} - found
        if not more:
            return found
        found |= more


PLANT_CLASSES = _plant_classes()

NAMES_A_PLANT_CLASS: dict[str, str] = {}
"""Modules outside ``nhmm.plants`` allowed to name a concrete plant class, with the reason."""


def plant_class_uses(tree: ast.AST) -> tuple[list[str], list[str]]:
    """(the concrete plant classes a module's code names, its ``isinstance`` /
    ``issubclass`` tests on any plant class), each as ``line: text``."""
    names, tests = [], []
    concrete = PLANT_CLASSES - {"Plant"}
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in concrete:
            names.append(f"{node.lineno}: {node.id}")
        elif isinstance(node, ast.Attribute) and node.attr in concrete:
            names.append(f"{node.lineno}: {ast.unparse(node)}")
        elif isinstance(node, ast.alias) and node.name.rpartition(".")[2] in concrete:
            names.append(f"{node.lineno}: import {node.name}")
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("isinstance", "issubclass")
            and len(node.args) == 2
        ):
            classes = {n.id for n in ast.walk(node.args[1]) if isinstance(n, ast.Name)} | {
                n.attr for n in ast.walk(node.args[1]) if isinstance(n, ast.Attribute)
            }
            if classes & PLANT_CLASSES:
                tests.append(f"{node.lineno}: {ast.unparse(node)}")
    return names, tests


def test_nothing_outside_plants_asks_what_kind_of_plant_it_has():
    """docs/ARCHITECTURE.md: outside ``nhmm.plants`` no module names a concrete plant class
    (``MujocoPlant``, ...) or tests an object against any plant class; what differs goes
    through the capabilities of ``Plant`` (``run_steps``, ``why_not_native``, ...)."""
    assert {"Plant", "KinematicPlant", "IdealPlant", "MujocoPlant"} <= PLANT_CLASSES
    named, tested, stale = [], [], []
    for name, path in MODULES.items():
        if name == PLANTS_PKG or name.startswith(PLANTS_PKG + "."):
            continue
        names, tests = plant_class_uses(ast.parse(path.read_text()))
        tested += [f"{name}:{t}" for t in tests]
        if name in NAMES_A_PLANT_CLASS:
            stale += [] if names else [name]
        else:
            named += [f"{name}:{n}" for n in names]
    assert named == [], "names a plant class: " + "; ".join(named)
    assert tested == [], "tests a plant's class: " + "; ".join(tested)
    assert stale == [], f"listed in NAMES_A_PLANT_CLASS but names none: {stale}"


def test_the_plant_class_check_catches_what_it_should():
    """The check above on code that does it: an isinstance on a plant class, a name."""
    names, tests = plant_class_uses(
        ast.parse(
            "from nhmm.plants.mujoco.plant import MujocoPlant\n"
            "if isinstance(p, (Plant, int)): pass\n"
            "x = plants.base.KinematicPlant\n"
        )
    )
    assert [n.split(":")[0] for n in names] == ["1", "3"]
    assert tests == ["2: isinstance(p, (Plant, int))"]
