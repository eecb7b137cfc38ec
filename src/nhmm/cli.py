"""The ``nhmm`` command line: run scenarios headless, list the bundled ones."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from nhmm import __version__
from nhmm.bundled import bundled_scenarios, resolve_scenario
from nhmm.errors import NhmmError, ScenarioError
from nhmm.outputs import make_out_dir, print_table, save_arrays, write_json_atomic
from nhmm.plants import PLANTS

EXAMPLES = """examples:
  nhmm list
  nhmm run paper_7_2_platform_astolfi
  nhmm run scenarios/paper_7_1_arm_ncs.toml --out /tmp/ncs --duration 12
  nhmm inspect recordings/paper_7_1_arm_ncs_kinematic/run.rrd
"""


def cmd_run(args: argparse.Namespace) -> int:
    from nhmm.metrics import summarize
    from nhmm.plots import plot_run
    from nhmm.run import simulate
    from nhmm.scenario import load_scenario

    path = resolve_scenario(args.scenario)
    sc = load_scenario(path)
    plant = sc.plant if args.plant is None else args.plant
    out_dir = Path(args.out) if args.out is not None else Path("recordings") / f"{sc.name}_{plant}"
    make_out_dir(out_dir)
    from nhmm.recording.session import RecordOptions

    opts = RecordOptions(
        mcap=False if args.no_mcap or args.no_record else None,
        rrd=False if args.no_rrd or args.no_record else None,
        rate_hz=args.record_rate,
    )
    try:
        res = simulate(sc, plant=plant, duration=args.duration, record_dir=out_dir, record=opts)
    except ScenarioError as err:  # checks that need the plant: name the file too
        raise ScenarioError(f"{path}: {err}") from None
    summary = summarize(res)
    if res.plant != "kinematic":
        from nhmm.metrics import drift

        try:
            kin = simulate(sc, plant="kinematic", duration=args.duration, progress=False)
        except ScenarioError as err:  # e.g. a step the continuous law cannot be resolved with
            summary["drift_skipped"] = f"no kinematic twin: {err}"
        else:
            summary["drift"] = drift(res, kin)
    save_arrays(out_dir / "arrays.npz", res)
    summary["scenario_file"] = str(path)
    summary["nhmm_version"] = __version__
    write_json_atomic(out_dir / "summary.json", summary)
    plots = plot_run(res, out_dir)
    summary["plots"] = [p.name for p in plots]
    write_json_atomic(out_dir / "summary.json", summary)
    print_table(summary, out_dir)
    if res.status != "ok":
        print(f"nhmm: run stopped early: {res.status}", file=sys.stderr)
        return 1
    if summary["status"] != "ok":
        print(f"nhmm: {summary['status']}", file=sys.stderr)
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    from nhmm.scenario import load_scenario

    for p in bundled_scenarios():
        sc = load_scenario(p)
        print(f"{p.stem:40s} {sc.description}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from nhmm.compare import PLANT_ORDER, format_table, load_run, plot, table

    run_dirs: list[Path] = []
    names = []
    for item in args.items:
        p = Path(item)
        if p.is_dir():
            run_dirs.append(p)
            continue
        scen = resolve_scenario(item)
        names.append(scen.stem)
        for plant in args.plants or PLANT_ORDER:
            out = Path("recordings") / f"{scen.stem}_{plant}"
            print(f"nhmm compare: running {scen.stem} on {plant} -> {out}", file=sys.stderr)
            rc = main(
                ["run", str(scen), "--plant", plant, "--out", str(out), "--no-record"]
                + (["--duration", str(args.duration)] if args.duration else [])
            )
            if rc == 2:
                return 2
            run_dirs.append(out)
    runs = [load_run(d) for d in run_dirs]
    rows = table(runs)
    out_dir = (
        Path(args.out)
        if args.out
        else Path("recordings") / ("compare_" + ("_".join(names) if names else "runs"))
    )
    out_dir.mkdir(parents=True, exist_ok=True)
    plots = plot(runs, out_dir)
    write_json_atomic(out_dir / "compare.json", {"runs": [str(d) for d in run_dirs], "table": rows})
    print(format_table(rows))
    print(f"  plots: {', '.join(str(p) for p in plots)}")
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    from nhmm.recording.inspect import format_report, inspect_file

    for f in args.files:
        info = inspect_file(Path(f))
        print(json.dumps(info, indent=2) if args.json else format_report(info))
    return 0


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number > 0")
    return value


def cmd_recover(args: argparse.Namespace) -> int:
    from nhmm.recording.recover import recover_run

    for r in recover_run(Path(args.run_dir)):
        if r.action == "recovered":
            extra = f", {r.messages} messages up to t = {r.end_s:.6g} s" if r.end_s else ""
            print(f"  {r.path}: recovered (original kept as {r.path.name}.truncated{extra})")
        else:
            print(f"  {r.path}: {r.action}")
    return 0


def build_parser() -> argparse.ArgumentParser:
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
    command(
        "list",
        cmd_list,
        "list the bundled scenarios",
        "List the bundled scenarios, one line each.",
        "nhmm list",
    )
    cmp = command(
        "compare",
        cmd_compare,
        "compare runs or a scenario on several plants",
        "Table (final error, drift against the kinematic run, turns, max torque, max slip, "
        "friction-cone use, gear-train deflection) and "
        "Fig 4/5-style plots. A scenario is run on the kinematic, ideal and mujoco plants first.",
        "nhmm compare paper_7_1_arm_ncs",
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
    ins = command(
        "inspect",
        cmd_inspect,
        "show what a recording holds",
        "Topics / entities, message or row counts, time span, scenario of a recording.",
        "nhmm inspect recordings/paper_7_1_arm_ncs_kinematic/run.mcap",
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
        "nhmm recover recordings/paper_7_1_arm_ncs_mujoco",
    )
    rec.add_argument("run_dir", metavar="RUN_DIR", help="the run's output folder")
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit:  # usage errors (rc 2) and --help / --version (rc 0)
        return int(exit.code or 0)
    try:
        return int(args.func(args))
    except ScenarioError as err:
        print(f"nhmm: {err}", file=sys.stderr)
        return 2
    except NhmmError as err:
        print(f"nhmm: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
