"""The scenarios that ship with nhmm, and how a name or a path finds one."""

from __future__ import annotations

from pathlib import Path

from nhmm.errors import NhmmError, ScenarioError


def package_data(name: str, marker: str = "") -> Path:
    """The folder ``name`` (``scenarios`` or ``models``) that ships with nhmm.

    In an installed wheel it sits inside the package (``importlib.resources``); in a
    source checkout (editable install) at the repository's top level. ``marker`` is a
    file that must exist in it.
    """
    from importlib.resources import files

    here = Path(str(files("nhmm")))
    for cand in (here / name, here.parents[1] / name):
        if cand.is_dir() and (not marker or (cand / marker).is_file()):
            return cand
    raise NhmmError(f"nhmm's {name}/ not found (looked in the package {here} and the source tree)")


def bundled_scenario_dir() -> Path:
    """Where the bundled scenarios live: in the wheel, or in the source tree."""
    return package_data("scenarios")


def bundled_scenarios() -> list[Path]:
    """The bundled scenario files, sorted by name."""
    return sorted(bundled_scenario_dir().glob("*.toml"))


def resolve_scenario(arg: str) -> Path:
    """A path to a scenario file, or the name of a bundled one."""
    from nhmm.file_input import not_regular

    p = Path(arg)
    if p.is_file():
        return p
    if (what := not_regular(p)) is not None:
        raise ScenarioError(f"scenario {arg!r}: is {what}, not a scenario file (a regular file)")
    names = {s.stem: s for s in bundled_scenarios()}
    if arg in names:
        return names[arg]
    if arg.endswith(".toml") and Path(arg).name[:-5] in names and not p.exists():
        return names[Path(arg).name[:-5]]
    raise ScenarioError(
        f"scenario {arg!r}: no such file, and not a bundled scenario; bundled are: "
        + ", ".join(sorted(names))
    )
