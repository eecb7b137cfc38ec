"""The figures a paper can use: legends name exactly what is drawn, axes carry units,
identical curves are drawn once, the paper style writes one-column vector files with
embedded fonts, and the study ECDF is the empirical CDF (from 0; one run is a curve)."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import matplotlib.colors
import numpy as np
import pytest

import nhmm
from nhmm.comparison import run_of, tag_duplicates
from nhmm.comparison_plots import error_figures, plot_errors, run_figures
from nhmm.metrics import window_stats
from nhmm.plots import PAPER
from nhmm.study.report import ecdf_figure, ecdf_steps


def labelled_artists(fig) -> list:
    """Artists that carry a legend label (matplotlib's rule: not starting with "_")."""
    out = []
    for ax in fig.axes:
        for a in [*ax.lines, *ax.collections, *ax.patches]:
            lab = a.get_label()
            if lab and not lab.startswith("_"):
                out.append(a)
    return out


def legend_texts(fig) -> list[str]:
    """The legend entries, each as one line (a wrapped label joined again)."""
    legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)
    texts = [t.get_text() for lg in legends if lg is not None for t in lg.get_texts()]
    return [" ".join(t.replace("\u00a0", " ").split()) for t in texts]


def is_drawn(artist) -> bool:
    """A visible artist with at least one finite point."""
    if not artist.get_visible():
        return False
    if hasattr(artist, "get_ydata"):
        y = np.asarray(artist.get_ydata(), dtype=float)
        return bool(np.isfinite(y).any())
    paths = artist.get_paths() if hasattr(artist, "get_paths") else [artist.get_path()]
    return any(len(p.vertices) for p in paths)


def check_legend_matches_drawing(fig) -> None:
    labels = [" ".join(a.get_label().replace("\u00a0", " ").split()) for a in labelled_artists(fig)]
    texts = legend_texts(fig)
    assert len(texts) == len(set(texts)), f"a legend entry twice: {texts}"
    assert set(texts) == set(labels), f"legend {texts} vs labelled artists {labels}"
    for a in labelled_artists(fig):
        assert is_drawn(a), f"{a.get_label()!r}: labelled but not drawn"
    titles = " ".join(ax.get_title() for ax in fig.axes)
    if "dotted" in titles:
        assert any(ln.get_linestyle() == ":" for ax in fig.axes for ln in ax.lines)


def check_units(fig) -> None:
    for ax in fig.axes:
        for text in (ax.get_xlabel(), ax.get_ylabel()):
            if text:
                assert re.search(r"\[[^\]]+\]", text), f"no unit in the axis label {text!r}"


@pytest.fixture(scope="module")
def runs():
    """The 7.1 arm, NCS open loop on the kinematic and the mujoco plant (0.3 s)."""
    kin = nhmm.simulate("paper_7_1_arm_ncs", duration=0.3)
    muj = nhmm.simulate("paper_7_1_arm_ncs", plant="mujoco", duration=0.3)
    return [run_of(kin), run_of(muj)]


def test_every_legend_names_what_is_drawn_and_axes_have_units(runs):
    tag_duplicates(runs)
    figures = error_figures(runs) + run_figures(runs)
    assert {stem for stem, _ in figures} >= {
        "errors_arm",
        "errors_platform",
        "paper_7_1_arm_ncs_joints",
        "paper_7_1_arm_ncs_xy",
    }
    for _, fig in figures:
        check_legend_matches_drawing(fig)
        check_units(fig)
    errors = dict(figures)["errors_arm"]
    assert all(ax.get_yscale() == "log" for ax in errors.axes if ax.get_ylabel())


def test_without_a_kinematic_run_no_entry_says_kinematic(runs):
    mujoco_only = [runs[1]]
    for _, fig in error_figures(mujoco_only) + run_figures(mujoco_only):
        check_legend_matches_drawing(fig)
        assert not any("kinematic" in t for t in legend_texts(fig))
        assert not any("kinematic" in ax.get_title() for ax in fig.axes)


def test_identical_curves_are_drawn_once_naming_both_runs(runs):
    """Two runs with the same platform error (here: the same run twice, other folders)."""
    a = replace(runs[1], path=Path("open_loop"))
    b = replace(runs[1], path=Path("feedback"))
    pair = [a, b]
    tag_duplicates(pair)
    fig = dict(error_figures(pair))["errors_platform"]
    check_legend_matches_drawing(fig)
    for ax in fig.axes:
        if ax.get_ylabel():
            curves = [ln for ln in ax.lines if ln.get_label() != "window start"]
            assert len(curves) == 1  # one curve per panel, not two on top of each other
    for text in legend_texts(fig):  # a curve per panel (each with its window figures)
        if text != "window start":
            assert "open_loop" in text and "feedback" in text and " = " in text


def test_window_figures_are_in_the_legend(runs):
    """summary.json's hold-window figures of each error are named in its legend entry."""
    r = runs[1]  # 0.3 s: the plan's hold window (from 10 s) is empty; take one from 0.1 s
    w = window_stats(r.arrays["t"], r.arrays["error_arm_max_joint_rad"], 0.1)
    held = replace(r, summary={**r.summary, "window": {"arm_max_joint_rad": w}})
    fig = dict(error_figures([held]))["errors_arm"]
    check_legend_matches_drawing(fig)
    (text,) = [t for t in legend_texts(fig) if "mujoco" in t]
    assert f"max {w['max']:.2g}" in text and f"median {w['median']:.2g}" in text
    assert "t ≥ 0.1 s" in text and "window start" in legend_texts(fig)
    empty = dict(error_figures([r]))["errors_arm"]  # no sample in the window: no figures
    assert not any("median" in t for t in legend_texts(empty))


def test_a_correcting_law_s_events_are_marked_and_named(runs):
    """summary.json's ``events`` (when the first plan ended, when each correction started)
    are drawn as ticks at those instants in the curve's colour, each kind in the legend."""
    r = runs[1]
    events = {"arm": {"plan_end_s": [0.1], "correction_start_s": [0.1, 0.15, 0.2]}}
    fed = replace(r, path=Path("feedback"), summary={**r.summary, "events": events})
    pair = [replace(r, path=Path("open_loop")), fed]
    tag_duplicates(pair)
    fig = dict(error_figures(pair))["errors_arm"]
    check_legend_matches_drawing(fig)
    texts = legend_texts(fig)
    assert any("the first plan ends (at t = 0.1 s)" in t for t in texts)
    assert any("a correction starts (3 times)" in t for t in texts)
    (panel,) = [ax for ax in fig.axes if ax.get_ylabel()]
    ticks = {c.get_label(): c for c in panel.collections if "start" in c.get_label()}
    (corr,) = [c for lab, c in ticks.items() if "correction" in lab]
    xs = sorted(seg[0][0] for seg in corr.get_segments())
    assert xs == [0.1, 0.15, 0.2]
    curve = next(ln for ln in panel.lines if "feedback" in ln.get_label())
    assert np.allclose(corr.get_colors()[0][:3], matplotlib.colors.to_rgb(curve.get_color()))


def test_paper_style_writes_one_column_vector_files_with_embedded_fonts(runs, tmp_path):
    files = plot_errors(runs, tmp_path, PAPER)
    assert {p.suffix for p in files} == {".pdf", ".svg"}
    pdf = (tmp_path / "errors_arm.pdf").read_bytes()
    box = re.search(rb"/MediaBox \[ *0 0 ([0-9.]+) ([0-9.]+) *\]", pdf)
    assert box and abs(float(box.group(1)) - 3.5 * 72) < 0.5  # 3.5 in = 252 pt wide
    assert b"/FontFile2" in pdf and b"/Type3" not in pdf  # TrueType embedded (fonttype 42)
    svg = (tmp_path / "errors_arm.svg").read_text()
    assert 'width="252pt"' in svg


def test_ecdf_is_the_empirical_cdf_from_zero():
    x, y = ecdf_steps(np.array([3.0, 1.0]), n_runs=2, lo=0.5, hi=10.0)
    assert list(x) == [0.5, 1.0, 3.0, 10.0] and list(y) == [0.0, 0.5, 1.0, 1.0]
    x, y = ecdf_steps(np.array([2.0]), n_runs=1, lo=1.0, hi=4.0)  # one run: a step 0 -> 1
    assert list(y) == [0.0, 1.0, 1.0]
    x, y = ecdf_steps(np.array([2.0]), n_runs=4, lo=1.0, hi=4.0)  # 3 of 4 failed
    assert y[-1] == 0.25


def test_ecdf_figure_draws_a_group_of_one_run():
    row = {"failed": False, "summary.errors.arm_max_joint_rad": 1e-3}
    groups = {("ncs", "mujoco"): [row], ("ncs", "ideal"): [row, {**row, "failed": True}]}
    fig = ecdf_figure(groups, "summary.errors.arm_max_joint_rad", "errors.arm_max_joint_rad", "t")
    check_legend_matches_drawing(fig)
    check_units(fig)
    lines = [ln for ax in fig.axes for ln in ax.lines]
    assert len(lines) == 2
    for ln in lines:
        assert ln.get_ydata()[0] == 0.0 and len(ln.get_xdata()) == 3


@pytest.mark.parametrize(("factor", "curves"), [(1 + 1e-4, 1), (1.01, 2)])
def test_curves_closer_than_a_line_width_are_one(runs, factor, curves):
    """log10 apart by 4e-5 (factor 1 + 1e-4): one curve "A ≈ B"; by 4e-3 (1 %): two."""
    a = replace(runs[1], path=Path("open_loop"))
    arrays = {**runs[1].arrays}
    arrays["error_platform_position_m"] = arrays["error_platform_position_m"] * factor
    b = replace(runs[1], path=Path("feedback"), arrays=arrays)
    pair = [a, b]
    tag_duplicates(pair)
    fig = dict(error_figures(pair))["errors_platform"]
    check_legend_matches_drawing(fig)
    panel = next(ax for ax in fig.axes if ax.get_ylabel().startswith("position"))
    assert len([ln for ln in panel.lines if ln.get_label() != "window start"]) == curves
    if curves == 1:
        assert any(" ≈ " in t for t in legend_texts(fig))
