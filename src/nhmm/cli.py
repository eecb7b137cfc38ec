"""The ``nhmm`` command line: run scenarios headless, list the bundled ones."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

from nhmm import __version__
from nhmm.bundled import bundled_scenarios, resolve_scenario
from nhmm.cli_types import EXAMPLES, add_style_argument, positive_float
from nhmm.errors import NhmmError, ScenarioError
from nhmm.law_table import LAW_OPTION, LIST_DOC, LIST_LAWS
from nhmm.outputs import print_table
from nhmm.plants import PLANTS
from nhmm.study.cli import add_study_commands


def cmd_run(args: argparse.Namespace) -> int:
    """``nhmm run``: one scenario headless into its folder (summary.json, plots, recordings)."""
    from nhmm.controllers import laws_from_options
    from nhmm.outputs import run_to_folder
    from nhmm.recording.session import RecordOptions

    path = resolve_scenario(args.scenario)
    opts = RecordOptions(
        mcap=False if args.no_mcap or args.no_record else None,
        rrd=False if args.no_rrd or args.no_record else None,
        rate_hz=args.record_rate,
        view=args.view,
        connect=args.connect,
    )
    if args.connect and not args.view:
        raise ScenarioError("--connect URL goes with --view (rerun)")
    run = run_to_folder(
        path,
        plant=args.plant,
        duration=args.duration,
        out_dir=Path(args.out) if args.out is not None else None,
        record=opts,
        overrides=parse_sets(args.set),
        progress=progress_mode(args),
        laws=laws_from_options(args.platform_law, args.arm_law),
        isolate=args.view is None,  # a viewer started by the run is waited for here
    )
    if not args.quiet:
        print_table(run.summary, run.out_dir)
    if args.view == "rerun":
        from nhmm.recording.viewer_process import SPAWNED, wait_for_viewers

        if SPAWNED:  # what --view started ends with nhmm: when the user is done with it
            print("nhmm: viewer open; close it or press Ctrl-C to end", file=sys.stderr)
            wait_for_viewers()
    if run.stopped_early:
        print(f"nhmm: run stopped early: {run.summary['status']}", file=sys.stderr)
        return 1
    if run.summary["status"] != "ok":
        print(f"nhmm: {run.summary['status']}", file=sys.stderr)
    return 0


def parse_sets(items: list[str] | None) -> dict[str, Any]:
    """``--set KEY=VALUE`` items as overrides; VALUE is read as a TOML value (a number,
    true/false, a quoted string, an array), or taken as a plain string if it is none.
    """
    import tomllib

    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, e.g. platform.controller.k=2")
        try:
            value: Any = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        out[key.strip()] = value
    return out


def progress_mode(args: argparse.Namespace) -> bool | str:
    """--quiet: none; a terminal: the bar; otherwise a line every few seconds."""
    return False if args.quiet else (True if sys.stderr.isatty() else "lines")


def cmd_list(args: argparse.Namespace) -> int:
    """``nhmm list``: the bundled scenarios (``--laws``: the registered laws)."""
    from nhmm.law_table import print_laws
    from nhmm.scenario import load_scenario

    if args.laws:
        return print_laws()
    for p in bundled_scenarios():
        sc = load_scenario(p)
        print(f"{p.stem:40s} {sc.description}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """``nhmm compare``: runs, or a scenario on several plants, side by side."""
    from nhmm.comparison import compare, runs_of_items

    items, names = runs_of_items(args.items, plants=args.plants, duration=args.duration)
    out_dir = (
        Path(args.out)
        if args.out
        else Path("recordings") / ("compare_" + ("_".join(names) if names else "runs"))
    )
    result = compare(items, out_dir=out_dir, style=args.style)
    print(result.text)
    print(f"  every column, full statuses: {out_dir / 'compare.json'}")
    print(f"  plots: {', '.join(str(p) for p in result.plots)}")
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    """``nhmm inspect``: what a recording holds."""
    from nhmm.recording.inspect import format_report, inspect_file

    infos = [inspect_file(Path(f)) for f in args.files]
    if args.json:  # one JSON document: an object for one file, an array for several
        print(json.dumps(infos[0] if len(infos) == 1 else infos, indent=2))
    else:
        print("\n".join(format_report(info) for info in infos))
    return 0


def cmd_recover(args: argparse.Namespace) -> int:
    """``nhmm recover``: make a killed run's recordings complete files."""
    from nhmm.recording.recover import recover_run

    for r in recover_run(Path(args.run_dir)):
        if r.action == "recovered":
            extra = f", {r.messages} messages up to t = {r.end_s:.6g} s" if r.end_s else ""
            print(f"  {r.path}: recovered (original kept as {r.path.name}.truncated{extra})")
        else:
            print(f"  {r.path}: {r.action}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``nhmm`` argument parser with its subcommands."""
    parser = argparse.ArgumentParser(
        prog="nhmm",
        description="Simulate and control (nh, nh) mobile manipulators.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"nhmm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name: str, func: Any, help: str, description: str, example: str) -> Any:
        p = sub.add_parser(
            name,
            help=help,
            description=description,
            epilog=f"example:\n  {example}\n",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        p.set_defaults(func=func)
        return p

    run = command(
        "run",
        cmd_run,
        "run a scenario headless",
        "Run a scenario headless; write summary.json, PNG plots, run.mcap and run.rrd.",
        "nhmm run paper_7_2_platform_astolfi --duration 30",
    )
    run.add_argument("scenario", help="a scenario TOML file, or the name of a bundled scenario")
    run.add_argument(
        "--out", metavar="DIR", help="output folder (default recordings/<name>_<plant>)"
    )
    run.add_argument(
        "--plant", choices=list(PLANTS), help="plant, overriding the file's: %(choices)s"
    )
    run.add_argument("--duration", metavar="S", type=positive_float, help="simulated time [s]")
    run.add_argument("--no-mcap", action="store_true", help="do not write run.mcap")
    run.add_argument("--no-rrd", action="store_true", help="do not write run.rrd")
    run.add_argument("--no-record", action="store_true", help="write neither recording")
    run.add_argument("--record-rate", metavar="HZ", type=positive_float, help="record rate [Hz]")
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key (dotted, validated like the file; repeatable), "
        "e.g. nhmm run paper_7_2_platform_astolfi --set platform.controller.k=2 "
        "--set dynamics.Km=100",
    )
    run.add_argument(
        "--quiet", action="store_true", help="no table and no progress (summary.json only)"
    )
    for part in ("platform", "arm"):  # docs/guide/own_law.md
        run.add_argument(f"--{part}-law", metavar="MODULE:NAME", help=LAW_OPTION % part)
    run.add_argument(
        "--view",
        nargs="?",
        const="rerun",
        choices=["rerun", "mujoco"],
        help="watch the run live: 'rerun' (default) streams to a Rerun viewer (spawned, or "
        "--connect URL), 'mujoco' opens MuJoCo's passive viewer (mujoco plant)",
    )
    run.add_argument(
        "--connect",
        metavar="URL",
        help="with --view: a running Rerun viewer's gRPC URL "
        "(e.g. rerun+http://127.0.0.1:9876/proxy)",
    )
    lst = command("list", cmd_list, "list the bundled scenarios (--laws: the laws)", *LIST_DOC)
    lst.add_argument("--laws", action="store_true", help=LIST_LAWS)
    cmp = command(
        "compare",
        cmd_compare,
        "compare runs or a scenario on several plants",
        "Table (final error, drift against the kinematic run, turns, max torque, max slip, "
        "friction-cone use, gear-train deflection) and "
        "Fig 4/5-style plots. A scenario is run on the kinematic, ideal and mujoco plants first.",
        "nhmm compare paper_7_1_arm_ncs --duration 2",
    )
    cmp.add_argument(
        "items", nargs="+", metavar="RUN_OR_SCENARIO", help="a run folder or a scenario"
    )
    cmp.add_argument(
        "--plants",
        nargs="+",
        choices=list(PLANTS),
        help="plants to run a scenario on (default all three)",
    )
    cmp.add_argument("--duration", metavar="S", type=positive_float, help="simulated time [s]")
    cmp.add_argument(
        "--out", metavar="DIR", help="output folder (default recordings/compare_<name>)"
    )
    add_style_argument(cmp)
    ins = command(
        "inspect",
        cmd_inspect,
        "show what a recording holds",
        "Topics / entities, message or row counts, time span, scenario of a recording.",
        "nhmm inspect recordings/paper_7_2_platform_astolfi_kinematic/run.mcap",
    )
    ins.add_argument("files", nargs="+", metavar="FILE", help="a .mcap or .rrd file")
    ins.add_argument("--json", action="store_true", help="print JSON")
    rec = command(
        "recover",
        cmd_recover,
        "make the recordings of a killed run complete files",
        "Rewrite run.mcap and run.rrd of a run that was killed (kill -9, power loss) as "
        "complete files, up to the last chunk written (at most 0.5 s of simulated time is "
        "lost); the originals are kept as *.truncated. Complete files are left alone.",
        "nhmm recover recordings/paper_7_2_platform_astolfi_kinematic",
    )
    rec.add_argument("run_dir", metavar="RUN_DIR", help="the run's output folder")
    add_study_commands(command)
    return parser


INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT), as shells report it."""


def main(argv: list[str] | None = None) -> int:
    """The command line (``argv``: None for ``sys.argv``); returns the exit status."""
    rc = _main(argv)
    if rc == INTERRUPTED and argv is None:
        # Ctrl-C from the command line: all is saved; leave now rather than after the
        # interpreter's teardown of numba, MuJoCo and pyarrow (1.5 s measured)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(rc)
    return rc


def _main(argv: list[str] | None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit:  # usage errors (rc 2) and --help / --version (rc 0)
        return int(exit.code or 0)
    try:
        return int(args.func(args))
    except BrokenPipeError:  # the reader went away (`nhmm list | head -1`): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the exit's flush does not fail too
        return 0
    except KeyboardInterrupt:  # Ctrl-C outside a run (a run stops itself and reports)
        print("nhmm: interrupted", file=sys.stderr)
        return INTERRUPTED
    except ScenarioError as err:
        print(f"nhmm: {err}", file=sys.stderr)
        return 2
    except NhmmError as err:
        print(f"nhmm: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
