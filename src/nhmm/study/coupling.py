"""The coupling of a study whose laws are the product of two axes (``cross``: a platform law
× an arm law, labelled ``"<platform law>+<arm law>"``): how the choice of one part's law
changes how the other part does.

For each pair (p, a) and plant:

- the arm's cross-effect: the arm's window max with the platform law changed, over its
  window max with the reference platform law p0 (the arm law a held):
  ``E_arm(p, a) / E_arm(p0, a)``; 1 is no effect;
- the platform's cross-effect: ``E_plat(p, a) / E_plat(p, a0)``, a0 the reference arm law.

The reference law of an axis is the first, in the study's order, of those with the most
completed pairs: a law whose every run failed (the coupling's Astolfi platform tips
over) would leave every ratio empty.

``E`` is ``window.<key>.max`` of the summary (``arm_max_joint_rad``,
``platform_position_m``). Each axis's spread, the largest over the smallest of a part's
window max along the other axis, says in one number how much the other part's law matters.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from nhmm.study.leaderboard import PART_KEYS

SEPARATOR = "+"
"""Between a cross law's two labels (labels themselves cannot contain it)."""


def is_cross(rows: list[dict[str, Any]]) -> bool:
    """Whether the rows' laws are a ``cross`` product."""
    return bool(rows) and all(SEPARATOR in str(r["law"]) for r in rows)


def _window(row: dict[str, Any] | None, part: str) -> float | None:
    if row is None or row.get("failed"):
        return None
    v = row.get(f"summary.window.{PART_KEYS[part]}.max")
    return float(v) if isinstance(v, int | float) else None


def coupling_table(rows: list[dict[str, Any]], laws: list[str], plant: str) -> dict[str, Any]:
    """The window max of each part and the cross-effects, per pair, on one plant.

    Args:
        rows: The study's rows (one sample: the first row of each pair is used).
        laws: The planned law labels ``"p+a"``, in the study's order (the axes' orders).
        plant: The plant.

    Returns:
        ``platform_laws``, ``arm_laws`` (in order), ``pairs``: ``"p+a"`` -> ``arm``,
        ``platform`` (window max), ``arm_effect``, ``platform_effect`` (the ratios of the
        module docstring; None where a run is missing or failed), ``platform_reference``
        and ``arm_reference`` (the laws the ratios are over), ``spread``, and
        ``failed``: label -> the message of each run that did not complete.
    """
    p_laws = list(dict.fromkeys(law.split(SEPARATOR)[0] for law in laws))
    a_laws = list(dict.fromkeys(law.split(SEPARATOR)[1] for law in laws))
    by: dict[str, dict[str, Any]] = {}
    for r in sorted(rows, key=lambda r: r["index"]):
        if r["plant"] == plant:
            by.setdefault(r["law"], r)

    def completed(p: str, a: str) -> bool:
        return _window(by.get(f"{p}+{a}"), "arm") is not None

    p0 = max(p_laws, key=lambda p: (sum(completed(p, a) for a in a_laws), -p_laws.index(p)))
    a0 = max(a_laws, key=lambda a: (sum(completed(p, a) for p in p_laws), -a_laws.index(a)))
    pairs: dict[str, Any] = {}
    for p in p_laws:
        for a in a_laws:
            arm = _window(by.get(f"{p}+{a}"), "arm")
            plat = _window(by.get(f"{p}+{a}"), "platform")
            arm0 = _window(by.get(f"{p0}+{a}"), "arm")
            plat0 = _window(by.get(f"{p}+{a0}"), "platform")
            pairs[f"{p}+{a}"] = {
                "arm": arm,
                "platform": plat,
                "arm_effect": arm / arm0 if arm is not None and arm0 else None,
                "platform_effect": plat / plat0 if plat is not None and plat0 else None,
            }

    def spread(values: list[float | None]) -> float | None:
        v = [x for x in values if x is not None and x > 0]
        return max(v) / min(v) if len(v) >= 2 else None

    return {
        "plant": plant,
        "failed": {
            k: str(r.get("message") or r.get("status"))[:200]
            for k, r in by.items()
            if r.get("failed")
        },
        "platform_laws": p_laws,
        "arm_laws": a_laws,
        "platform_reference": p0,
        "arm_reference": a0,
        "pairs": pairs,
        "spread": {
            "arm_over_platform_laws": {
                a: spread([pairs[f"{p}+{a}"]["arm"] for p in p_laws]) for a in a_laws
            },
            "platform_over_arm_laws": {
                p: spread([pairs[f"{p}+{a}"]["platform"] for a in a_laws]) for p in p_laws
            },
        },
    }


def _g(v: float | None) -> str:
    return "—" if v is None else f"{v:.3g}"


def markdown(table: dict[str, Any]) -> str:
    """The coupling tables of one plant: rows platform laws, columns arm laws."""
    p_laws, a_laws, pairs = table["platform_laws"], table["arm_laws"], table["pairs"]
    p0, a0 = table["platform_reference"], table["arm_reference"]
    done = sum(v["arm"] is not None or v["platform"] is not None for v in pairs.values())
    lines = [
        "",
        f"## Coupling on {table['plant']} ({done} of {len(pairs)} pairs)",
        "",
    ]
    sections = (
        ("arm", "the arm's window max [rad]"),
        ("arm_effect", f"the arm's cross-effect: over its value with `{p0}`"),
        ("platform", "the platform's window max [m]"),
        ("platform_effect", f"the platform's cross-effect: over its value with `{a0}`"),
    )
    for key, title in sections:
        lines += [
            f"**{title}** (rows: platform law, columns: arm law)",
            "",
            "| platform \\ arm | " + " | ".join(a_laws) + " |",
            "|---|" + "---|" * len(a_laws),
        ]
        for p in p_laws:
            cells = [_g(pairs[f"{p}+{a}"][key]) for a in a_laws]
            lines.append(f"| {p} | " + " | ".join(cells) + " |")
        lines.append("")
    if table["failed"]:
        lines += ["Runs that did not complete (no window: — above):", ""]
        lines += [f"- `{k}`: {msg}" for k, msg in table["failed"].items()]
        lines.append("")
    sp = table["spread"]
    lines += [
        "Spread (largest over smallest window max along the other axis): the arm's over the "
        "platform laws, per arm law: "
        + ", ".join(f"{a} {_g(v)}" for a, v in sp["arm_over_platform_laws"].items())
        + "; the platform's over the arm laws, per platform law: "
        + ", ".join(f"{p} {_g(v)}" for p, v in sp["platform_over_arm_laws"].items())
        + ".",
        "",
    ]
    return "\n".join(lines)


def write(rows: list[dict[str, Any]], plan: dict[str, Any], dest: Path, md: Path) -> list[Path]:
    """Append each plant's coupling section to ``md`` and write ``dest/coupling.json``, when
    the study's laws are a cross product; returns the files written (none otherwise).
    """
    laws = list(dict.fromkeys(r["law"] for r in plan["runs"]))
    if not laws or not all(SEPARATOR in law for law in laws):
        return []
    plants = list(dict.fromkeys(r["plant"] for r in plan["runs"]))
    tables = [coupling_table(rows, laws, plant) for plant in plants]
    with md.open("a") as f:
        for t in tables:
            f.write(markdown(t))
    out = dest / "coupling.json"
    out.write_text(json.dumps(tables, indent=1) + "\n")
    return [out]


__all__ = ["coupling_table", "is_cross", "markdown", "write"]
