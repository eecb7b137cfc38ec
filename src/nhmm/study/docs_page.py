"""The leaderboards docs page, made from study folders in one command
(``nhmm study report DIR... --docs docs/leaderboards.md``): per study its report
(:func:`nhmm.study.report.report`), its leaderboards or coupling tables, its figures
(copied next to the page), how far it is ("n of N runs"), what its runs cost here and
under what load, and the projected wall time of the rest.

Cost: each finished row's ``wall_s`` (one run, one worker). A law × plant with no finished
row takes its cost from the folder's ``cost.jsonl`` (one probe run per law and plant:
lines of ``{"law", "plant", "wall_s"}``) if there is one. Load: the folder's ``load.log``
(lines ``<time> <1, 5, 15 min load averages> …``, written while the study ran).
"""

from __future__ import annotations

import json
import shutil
import statistics
from pathlib import Path
from typing import Any

from nhmm.study.results import Results, read_plan

INTRO = """\
The literature's stabilizers for chained systems (docs/literature.md) and the paper's
laws, side by side on the kinematic plant and on the mujoco plant (rolling by contact),
from the seeded starts of the paper's bundled studies: the 7.2 platform from the 100 ring
starts of `starts_7_2` (`studies/controllers_platform.toml`), the 7.1 arm from the 24
start/target pairs of `arm_targets_7_1` (`studies/controllers_arm.toml`), and the coupling
of the two parts' laws on the full robot (`studies/controllers_coupling.toml`). Each study
file's comment says why each law runs as long as it does and which window its errors are
quoted over.

Run and regenerate (`--limit N` runs the first N of the study's run order, a second call
resumes):

```sh
nhmm study run controllers_platform    # then controllers_arm, controllers_coupling
nhmm study report recordings/study_controllers_platform recordings/study_controllers_arm \\
    recordings/study_controllers_coupling --record-paths --docs docs/leaderboards.md
```

How long each took on this machine (2 cores shared with other work, load 2–5; each
study's section gives its cost per run): `controllers_platform`, 1400 runs, 11 min for
the kinematic half on one worker (its laws and Zhang–Hirschorn's 3·10⁶ RK4 steps a run
on the kinematic plant's native path) and 35 min for the mujoco half on two (2026-12-17,
22:43–23:31 UTC); `controllers_arm`, 480 runs, 56 min on one worker (2026-12-17, session
10, before the governed hybrid ran native); `controllers_coupling`, 70 runs of 60 s on
the full robot, 42 min on one worker beside the platform study and a CI run (its section's
cost table: the sum of its runs' wall). A study under way is reported on the runs it has:
every table says "n of N".

Known limits of these tables:

* A run that does not complete (tipped over, left its chart, diverged) is counted in
  "failed" and has no figures; the coupling section lists each one's message.
* **The literature's platform laws tip the platform over on mujoco from many ring
  starts** (`controllers_platform`, mujoco: homogeneous 40, sampled steering 31, Pomet
  26, Samson 11 of 100; Astolfi 1, sinusoidal and Zhang–Hirschorn 0). The governor keeps
  the motors' torque and the wheels' and gears' friction within their margins, but not
  the chassis' tilt: those runs end with the chassis tilted past 30° (Samson from one
  start at 1.17 s, the same step on the NumPy reference
  path, `NHMM_COMPILED=0`: not an artifact of the compiled paths). A tilt limit in the
  governor's step constraints is the fix it points to; not made.
* **The coupling's Astolfi platform tips over** (pair `astolfi+ncs_polynomial`, logged
  per step on mujoco): the arm at rest on its target holds 0.32 N m on joint 1 and
  loads the wheels 51.3 / 52.9 N (47.7 / 47.7 without the arm), and the wheels creep
  2e-14 m/s sideways (1e-18 without the arm). Astolfi's u2 = p2 x2 + p3 x3 / x1 and its
  derivative (the exact linearization's feed-forward) have gains growing as 1/x1 and
  1/x1² while the heading x1 decays as e^-t: at x1 = 1.3e-7 (16.0 s) an oscillation of
  v and ω at about 100 Hz starts, grows ×2.2 per 10 ms, and at 16.127 s x1 crosses 0,
  the law asks 27 m/s, both wheel motors saturate at 30 N m, the wheels leave the floor
  and the chassis tips at 16.55 s. The governor does not stop it (λ = 1 until the step
  it saturates). The platform alone, with no arm, creeps 1e-18 m/s and reaches 1.4e-8 m.
  A wider band (`x1_deadband = 1e-6`, `restarts = 0`) lets 6 of the 10 pairs of the
  Astolfi row run their 60 s, but not the arm laws that move late (ncs_iterative,
  sinusoidal), nor the homogeneous arm law (it tips at 17.45 s whatever the band: not
  this mechanism); the tables keep the law as in `controllers_platform`.
"""


def _costs(out: Path, rows: list[dict[str, Any]]) -> dict[tuple[str, str], tuple[float, str]]:
    """Per law × plant: the median wall time of one run [s] and where it comes from."""
    walls: dict[tuple[str, str], list[float]] = {}
    for r in rows:
        if isinstance(r.get("wall_s"), int | float):
            walls.setdefault((r["law"], r["plant"]), []).append(float(r["wall_s"]))
    out_costs = {g: (statistics.median(v), f"{len(v)} runs") for g, v in walls.items()}
    probe = out / "cost.jsonl"
    if probe.is_file():
        for line in probe.read_text().splitlines():
            d = json.loads(line)
            out_costs.setdefault((d["law"], d["plant"]), (float(d["wall_s"]), "1 probe"))
    return out_costs


def _probes(out: Path, rank_by: str) -> list[str]:
    """The probe runs of ``cost.jsonl`` as a table: what each law did on sample 0."""
    probe = out / "cost.jsonl"
    if not probe.is_file():
        return []
    lines = [
        'Probe runs (sample 0 of every law and plant, the cost column\'s "1 probe"; '
        "`recordings/cost/`): what each did.",
        "",
        f"| law | plant | simulated [s] | wall [s] | `{rank_by}` | slowdown | status |",
        "|---|---|---|---|---|---|---|",
    ]
    for line in probe.read_text().splitlines():
        d = json.loads(line)
        v = d.get(f"summary.{rank_by}")
        w = f"{v:.3g}" if isinstance(v, int | float) else "—"
        slow = d.get("summary.governor.slowdown")
        s = "—" if slow is None else f"{slow:.3g}"
        status = (d["message"] or d["status"])[:160].replace("|", "/")
        lines.append(
            f"| {d['law']} | {d['plant']} | {d.get('summary.duration_s', '—')} "
            f"| {d['wall_s']:.0f} | {w} | {s} | {status} |"
        )
    return [*lines, ""]


def _load(out: Path) -> str:
    """The 1-minute load averages logged while the study ran: min, median, max."""
    log = out / "load.log"
    if not log.is_file():
        return "not logged"
    vals = []
    for line in log.read_text().splitlines():
        parts = line.split()
        if len(parts) >= 4 and ":" in parts[0] and not parts[0].startswith(("start", "end")):
            try:
                vals.append(float(parts[1]))
            except ValueError:
                continue
    if not vals:
        return "not logged"
    return (
        f"1-min load average {min(vals):.1f} … {max(vals):.1f} (median "
        f"{statistics.median(vals):.1f}) over {len(vals)} samples, 2 cores"
    )


def study_section(out: Path, img: Path, page: Path) -> str:
    """One study's section of the page; its figures are copied into ``img``."""
    from nhmm.study.report import report

    written = report(out)
    plan = read_plan(out)
    rows = Results(out).rows()
    planned: dict[tuple[str, str], int] = {}
    for r in plan["runs"]:
        planned[(r["law"], r["plant"])] = planned.get((r["law"], r["plant"]), 0) + 1
    done: dict[tuple[str, str], int] = {}
    for r in rows:
        done[(r["law"], r["plant"])] = done.get((r["law"], r["plant"]), 0) + 1
    costs = _costs(out, rows)
    name = plan["name"]
    lines = [
        f"## {name}",
        "",
        f"**{len(rows)} of {len(plan['runs'])} runs finished** (folder `{out}`; the study "
        f"file as run is its `study.toml`). Load while it ran: {_load(out)}.",
        "",
        "Cost per run on this machine (each run's wall in its worker, at the load above) "
        "and the projected wall time of the runs not yet made:",
        "",
        "| law | plant | finished | planned | wall per run [s] (median, from) | rest [h] |",
        "|---|---|---|---|---|---|",
    ]
    total_rest, unknown = 0.0, 0
    for (law, plant), n in planned.items():
        have = done.get((law, plant), 0)
        cost = costs.get((law, plant))
        rest = None if cost is None else (n - have) * cost[0] / 3600
        total_rest += rest or 0.0
        unknown += rest is None and n > have
        c = "—" if cost is None else f"{cost[0]:.0f} ({cost[1]})"
        r_txt = "—" if rest is None else f"{rest:.2f}"
        lines.append(f"| {law} | {plant} | {have} | {n} | {c} | {r_txt} |")
    spent = sum(float(r["wall_s"]) for r in rows if isinstance(r.get("wall_s"), int | float))
    lines += [
        "",
        f"Runs made: {spent / 3600:.2f} h of run time. The rest: **{total_rest:.1f} h** on one "
        f"worker at this load"
        + (f" (and {unknown} cells with no cost measured)" if unknown else "")
        + ".",
        "",
    ]
    lines += _probes(out, plan["rank_by"])
    md = (out / "report" / "report.md").read_text()
    for head in ("## Leaderboard per plant", "## Coupling on"):
        if head in md:
            section = md[md.index(head) :].replace("\n### ", "\n#### ")
            lines.append(section.replace("## ", "### ", 1))
            break
    dest = img / name
    shutil.rmtree(dest, ignore_errors=True)  # figures of an earlier state of the study
    dest.mkdir(parents=True)
    for f in written:
        if f.suffix == ".png" and f.stem.split("_")[0] in ("time", "window", "paths"):
            shutil.copyfile(f, dest / f.name)
            rel = (dest / f.name).relative_to(page.parent)
            lines += ["", f"![{name}: {f.stem}]({rel.as_posix()})"]
    return "\n".join(lines) + "\n"


OLD_ROWS = """\
* **Rows made before the path lengths and the plan-end windows** (in {folders}): their
  path column is "—" (rows carry `path.platform_xy_m` / `path.arm_joint_rad` since), and
  their sinusoidal laws' windows are the fixed ones the files had then (platform from
  15 s, inside the governed plan that ends at about 15.1 s on mujoco; arm from 10 s,
  inside its 12 s plan, so the arm sinusoidal's window max is the plan still moving).
  The study files now start those windows at each run's own plan end + 1 s
  (`hold_after_plan_s`, studies/README.md); their folders' plan.json differs, so a run of
  the current files needs a new `--out` (or the old folder removed).
"""


def _old_rows(folders: list[Path]) -> list[Path]:
    """The folders with rows made before rows carried path lengths."""
    old = []
    for f in folders:
        rows = Results(f).rows()
        if rows and not any(k.startswith("path.") for r in rows for k in r):
            old.append(f)
    return old


def write_page(folders: list[Path], page: Path, intro: str = "") -> Path:
    """Write the page from the study folders (in order); returns its path."""
    if old := _old_rows(folders):
        intro = (
            intro.rstrip("\n")
            + "\n"
            + OLD_ROWS.format(folders=", ".join(f"`{f}`" for f in old))
            + "\n"
        )
    img = page.parent / "img" / "leaderboards"
    parts = [
        "# Leaderboards: the literature's stabilizers on the physics plant",
        "",
        "<!-- generated by: nhmm study report "
        + " ".join(str(f) for f in folders)
        + f" --docs {page} (do not edit by hand) -->",
        "",
        intro,
    ]
    parts += [study_section(f, img, page) for f in folders]
    page.write_text("\n".join(parts))
    return page


__all__ = ["study_section", "write_page"]
