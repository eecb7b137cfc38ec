"""``nhmm study run | status | report``: the study commands of the command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from nhmm.cli_types import add_style_argument, positive_int
from nhmm.errors import NhmmError

EXAMPLE = "nhmm study run mismatch_7_1 --limit 2 && nhmm study report recordings/study_mismatch_7_1"


def resolve_study(arg: str) -> Path:
    """A path to a study file, or the name of a bundled one (``studies/<name>.toml``)."""
    from nhmm.bundled import package_data

    p = Path(arg)
    if p.is_file():
        return p
    try:
        bundled = package_data("studies") / f"{arg}.toml"
    except NhmmError:
        bundled = p
    if bundled.is_file():
        return bundled
    raise NhmmError(
        f"study {arg!r}: no such file, and not a bundled study; bundled are: "
        + (", ".join(bundled_studies()) or "none (no studies/ folder found)")
    )


def bundled_studies() -> list[str]:
    """The names of the bundled studies (``studies/*.toml``)."""
    from nhmm.bundled import package_data

    try:
        return sorted(p.stem for p in package_data("studies").glob("*.toml"))
    except NhmmError:
        return []


def cmd_study_run(args: argparse.Namespace) -> int:
    """``nhmm study run``: run a study's unfinished runs; returns the exit code."""
    from nhmm.study.execute import StudyInterrupted, execute, record_worst
    from nhmm.study.spec import load_study

    plan = load_study(resolve_study(args.study))
    out = Path(args.out) if args.out else Path("recordings") / f"study_{plan.study.name}"
    try:
        counts = execute(
            plan,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            batch=args.batch,
            limit=args.limit,
            progress=not args.quiet,
        )
    except StudyInterrupted as stop:
        print(
            f"nhmm study run: interrupted; {stop.saved} of {stop.asked} runs saved "
            f"({out / 'results.parquet'}); run the same command to resume",
            file=sys.stderr,
        )
        return 130
    folders = record_worst(plan, out) if args.limit is None else []
    if args.limit is not None and plan.study.record_worst:
        print(
            f"  record_worst = {plan.study.record_worst} skipped under --limit (the worst of "
            "a part of the study are not the study's worst); run without --limit to record",
            file=sys.stderr,
        )
    print(
        f"study {plan.study.name}: {counts['ran']} runs now, {counts['skipped']} already done, "
        f"{counts['failed']} failed of those run now; {counts['asked']} of "
        f"{counts['planned']} planned -> {out / 'results.parquet'}"
    )
    for f in folders:
        print(f"  recorded: {f}")
    return 0


def cmd_study_status(args: argparse.Namespace) -> int:
    """``nhmm study status``: print how far a study folder is; returns the exit code."""
    from nhmm.study.results import status

    s = status(Path(args.dir))
    if args.json:
        print(json.dumps(s, indent=2))
        return 0
    print(
        f"study {s['study']}: {s['finished']} of {s['planned']} runs finished, {s['failed']} failed"
    )
    for cell, c in s["cells"].items():
        print(f"  {cell:40s} {c['finished']:5d} / {c['planned']:5d}  failed {c['failed']}")
    return 0


def cmd_study_report(args: argparse.Namespace) -> int:
    """``nhmm study report``: write a study folder's report; returns the exit code."""
    from nhmm.study.paths import record_paths
    from nhmm.study.report import report

    dirs = [Path(d) for d in args.dir]
    for d in dirs:
        if args.record_paths:
            for p in record_paths(d):
                print(f"  path: {p}")
        for p in report(d, style=args.style):
            print(f"  {p}")
    if args.docs:
        from nhmm.study.docs_page import INTRO, write_page

        print(f"  page: {write_page(dirs, Path(args.docs), INTRO)}")
    return 0


def add_study_commands(command: Any) -> None:
    """The ``study`` command and its subcommands, through cli's ``command`` helper."""
    study = command(
        "study",
        None,
        "sweeps and Monte Carlo over scenarios (run, status, report)",
        "Many runs of one scenario over laws, plants and varied parameters, locally or on a "
        "Dask cluster; results in one Parquet table; see studies/README.md.",
        EXAMPLE,
    )
    sub = study.add_subparsers(dest="study_command", required=True)

    def child(name: str, func: Any, help: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help, description=help)
        p.set_defaults(func=func)
        return p

    run = child("run", cmd_study_run, "run a study's unfinished runs (resumes a killed one)")
    run.add_argument("study", help="a study TOML file, or the name of a bundled study")
    run.add_argument("--out", metavar="DIR", help="study folder (default recordings/study_<name>)")
    run.add_argument(
        "--workers", metavar="N", type=positive_int, help="local processes (default: the cores)"
    )
    run.add_argument(
        "--batch",
        metavar="N",
        type=positive_int,
        default=None,
        help="runs a worker takes at once, stepped together as one batch of robots on the "
        "mujoco plant (default: batches of up to 8 that shrink to 1 at the end, so the "
        "workers finish together)",
    )
    run.add_argument(
        "--scheduler", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://10.0.0.1:8786"
    )
    run.add_argument(
        "--limit", metavar="N", type=positive_int, help="only the first N runs (a quick look)"
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    st = child("status", cmd_study_status, "how far a study folder is")
    st.add_argument("dir", metavar="DIR", help="the study folder")
    st.add_argument("--json", action="store_true", help="print JSON")
    rep = child("report", cmd_study_report, "figures and a Markdown table of a study folder")
    rep.add_argument("dir", metavar="DIR", nargs="+", help="the study folder(s)")
    rep.add_argument(
        "--record-paths",
        action="store_true",
        help="first simulate the median start's finished runs again, for the paths figure",
    )
    rep.add_argument(
        "--docs", metavar="PAGE", help="also write the leaderboards page of the folders (Markdown)"
    )
    add_style_argument(rep)
