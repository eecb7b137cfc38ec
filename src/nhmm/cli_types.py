"""The command line's argparse types and help text (``nhmm`` and ``nhmm study``)."""

from __future__ import annotations

import argparse
import math

EXAMPLES = """examples:
  nhmm list
  nhmm run paper_7_2_platform_astolfi
  nhmm run scenarios/paper_7_1_arm_ncs.toml --out recordings/ncs --duration 12
  nhmm inspect recordings/ncs/run.rrd
"""
"""The examples ``nhmm --help`` ends with."""


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number > 0")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be >= 1")
    return value


def add_style_argument(parser: argparse.ArgumentParser) -> None:
    """``--style screen|paper``: how a command draws its figures (:data:`nhmm.plots.STYLES`)."""
    parser.add_argument(
        "--style",
        choices=["screen", "paper"],
        default="screen",
        help="figures: 'screen' PNG (default), or 'paper' vector PDF and SVG one column "
        "(3.5 in) wide, fonts embedded",
    )
