"""The scenarios that ship with nhmm, and how a name or a path finds one."""

from __future__ import annotations

from pathlib import Path

from nhmm.errors import NhmmError, ScenarioError


def bundled_scenario_dir() -> Path:
    """Where the bundled scenarios live: in the wheel, or in the source tree."""
    here = Path(__file__).resolve().parent
    for cand in (here / "scenarios", here.parents[1] / "scenarios"):
        if cand.is_dir():
            return cand
    raise NhmmError("bundled scenarios not found (looked in the package and the source tree)")


def bundled_scenarios() -> list[Path]:
    return sorted(bundled_scenario_dir().glob("*.toml"))


def resolve_scenario(arg: str) -> Path:
    """A path to a scenario file, or the name of a bundled one."""
    p = Path(arg)
    if p.is_file():
        return p
    names = {s.stem: s for s in bundled_scenarios()}
    if arg in names:
        return names[arg]
    if arg.endswith(".toml") and Path(arg).name[:-5] in names and not p.exists():
        return names[Path(arg).name[:-5]]
    raise ScenarioError(
        f"scenario {arg!r}: no such file, and not a bundled scenario; bundled are: "
        + ", ".join(sorted(names))
    )
