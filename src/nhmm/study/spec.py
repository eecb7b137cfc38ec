"""Study files: many runs of one base scenario, over laws, plants and varied parameters.

A study (TOML, ``studies/``) names a base scenario, the laws to compare (each a set of
dotted overrides of the base, ``{}`` for the base itself), the plants, the parameters
varied (a grid of values, or draws from a distribution) and how many draws. Every key
is validated like a scenario's; errors name the file and the key. See
``studies/README.md``.

The runs. Draw s (s = 0 … samples − 1) of grid point g gives one parameter set; each
parameter set is run for every law and plant, so laws and plants are compared on the
same robots (common random numbers). Run i's parameters depend on the study's seed and
its sample index only: draw s uses ``numpy.random.default_rng([seed, s])``, the
parameters in the order of their keys, so the table is the same for any number of
workers and either engine.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, Strict, StrictInt, ValidationError, model_validator

from nhmm.bundled import resolve_scenario
from nhmm.config_types import Rng, StrictNum
from nhmm.config_types import StrictModel as _Strict
from nhmm.errors import NhmmError, ScenarioError
from nhmm.file_input import format_errors, read_toml
from nhmm.plants import PlantName
from nhmm.scenario import Scenario, load_scenario
from nhmm.study.law_keys import check_hold, split_hold, split_laws
from nhmm.study.vary import Vary

MAX_RUNS = 100_000
"""Most runs a study may plan."""


Axis = Literal["sample", "law", "plant"]
ORDER: tuple[Axis, ...] = ("sample", "law", "plant")
"""The default run order, outermost first: every law and plant of a sample before the next."""
AXES = 2
"""Law axes a ``cross`` takes (the platform's and the arm's)."""


class Study(_Strict):
    """A study file's keys (``studies/README.md``), validated."""

    version: Annotated[int, Strict(), Field(ge=1, le=1, description="file format version: 1")]
    name: Annotated[
        str, Strict(), Field(pattern=r"^[A-Za-z0-9_.-]+$", min_length=1, max_length=100)
    ]
    description: Annotated[str, Strict(), Field(max_length=1000)] = ""
    base: Annotated[str, Strict(), Field(min_length=1, max_length=1000)] = Field(
        description="the base scenario: a bundled name, or a path relative to the study file"
    )
    plants: Annotated[list[PlantName], Field(min_length=1, max_length=3)]
    laws: Annotated[dict[str, dict[str, Any]], Field(max_length=20)] = Field(
        default_factory=dict,
        description="label -> dotted overrides of the base ({} = the base as it is); "
        "platform_law / arm_law: a registered kind, a law table, or module:name",
    )
    cross: Annotated[
        dict[str, Annotated[dict[str, dict[str, Any]], Field(min_length=1, max_length=20)]],
        Field(max_length=AXES),
    ] = Field(
        default_factory=dict,
        description="two law axes, axis -> label -> overrides: the laws are their product, "
        "labelled '<label 1>+<label 2>' (instead of laws)",
    )
    order: Annotated[list[Axis], Field(min_length=3, max_length=3)] = Field(
        default_factory=lambda: list(ORDER),
        description="the run order, outermost first (what --limit and a resume run first)",
    )
    open_loop: Annotated[str, Strict(), Field(min_length=1, max_length=100)] | None = Field(
        default=None,
        description="the law the report's ratios divide by (default the law 'open_loop')",
    )
    vary: Annotated[dict[str, Vary], Field(max_length=50)] = Field(default_factory=dict)
    samples: Annotated[StrictInt, Field(ge=1, le=MAX_RUNS)] = Field(
        default=1, description="draws per grid point"
    )
    seed: Annotated[StrictInt, Field(ge=0, le=2**63 - 1)] = 0
    duration: Annotated[StrictNum, Rng(1e-3, 1e5)] | None = Field(
        default=None, description="every run's simulated time [s]; default the base's"
    )
    rank_by: Annotated[str, Strict(), Field(min_length=1, max_length=200)] = Field(
        default="errors.arm_max_joint_rad",
        description="the summary.json scalar the report and record_worst rank by",
    )
    record_worst: Annotated[StrictInt, Field(ge=0, le=100)] = Field(
        default=0, description="record (MCAP, .rrd) the N runs worst by rank_by"
    )

    @model_validator(mode="after")
    def _labels(self) -> Study:
        if bool(self.laws) == bool(self.cross):
            raise ValueError("give exactly one of 'laws' (1-20 laws) and 'cross' (two law axes)")
        if self.cross and len(self.cross) != AXES:
            raise ValueError(f"cross has axes {list(self.cross)}: give exactly {AXES}")
        for label in [*self.laws, *self.cross, *(k for v in self.cross.values() for k in v)]:
            if not label.replace("_", "").replace("-", "").isalnum():
                raise ValueError(f"law label {label!r}: letters, digits, '_' and '-' only")
        if len(set(self.plants)) != len(self.plants):
            raise ValueError(f"plants {self.plants}: each at most once")
        if sorted(self.order) != sorted(ORDER):
            raise ValueError(f"order = {self.order}: each of {list(ORDER)} once")
        laws = law_table(self)  # a key both axes set fails here, in the file's message
        if self.open_loop is not None and self.open_loop not in laws:
            raise ValueError(
                f"open_loop = {self.open_loop!r}: not a law of the study ({list(laws)})"
            )
        return self


@dataclass(frozen=True)
class Run:
    """One run of a study."""

    index: int
    sample: int
    law: str
    plant: str
    params: dict[str, Any]

    @property
    def run_id(self) -> str:
        """The run's id: ``<index>-<law>-<plant>`` (its folder and table key)."""
        return f"{self.index:06d}-{self.law}-{self.plant}"


@dataclass(frozen=True)
class StudyPlan:
    """A validated study with its base scenario and every run, in order."""

    study: Study
    source: Path
    base: Scenario
    scenarios: dict[str, Scenario]
    """Each law's scenario (the base with its overrides), validated."""
    runs: list[Run]
    python_laws: dict[str, dict[str, str]] = field(default_factory=dict)
    """Each law label's laws given in Python: ``{"platform_law": "module:name", ...}``."""
    holds: dict[str, float | None] = field(default_factory=dict)
    """Each law label's ``hold_after_plan_s`` [s] (None: the scenario's window)."""

    def scenario_of(self, run: Run) -> Scenario:
        """The run's scenario: its law's, with the run's parameters and duration."""
        over: dict[str, Any] = dict(run.params)
        if self.study.duration is not None:
            over["duration"] = self.study.duration
        if any(k.startswith("perturbation.encoder") for k in run.params):
            over["perturbation.noise_seed"] = noise_seed(self.study.seed, run.sample)
        return self.scenarios[run.law].with_overrides(
            over, source=f"{self.source}: run {run.run_id}"
        )


def law_table(study: Study) -> dict[str, dict[str, Any]]:
    """The study's laws, label -> overrides: ``laws`` as given, or the product of the two
    ``cross`` axes (label ``"<a>+<b>"``, the overrides of both; a key in both is an error).

    Raises:
        ValueError: The two axes' laws set the same key.
    """
    if not study.cross:
        return dict(study.laws)
    (ax_a, laws_a), (ax_b, laws_b) = study.cross.items()
    out: dict[str, dict[str, Any]] = {}
    for (a, over_a), (b, over_b) in itertools.product(laws_a.items(), laws_b.items()):
        both = sorted(set(over_a) & set(over_b))
        if both:
            raise ValueError(
                f"cross.{ax_a}.{a} and cross.{ax_b}.{b} both set {both}: an axis's laws must "
                "set keys of their own"
            )
        out[f"{a}+{b}"] = {**over_a, **over_b}
    return out


def noise_seed(seed: int, sample: int) -> int:
    """The encoder-noise seed of a sample: from the study's seed and the sample only."""
    return int(np.random.default_rng([seed, sample, 1]).integers(0, 2**62))


def parameter_sets(study: Study) -> list[dict[str, Any]]:
    """Every parameter set: the grid's product (keys in order) × ``samples`` draws each."""
    keys = sorted(study.vary)
    grid_keys = [k for k in keys if study.vary[k].is_grid]
    drawn = [k for k in keys if not study.vary[k].is_grid]
    axes = [study.vary[k].values or [] for k in grid_keys]
    out: list[dict[str, Any]] = []
    for point in itertools.product(*axes):
        for _ in range(study.samples):
            s = len(out)
            rng = np.random.default_rng([study.seed, s])
            params = dict(zip(grid_keys, point, strict=True))
            for k in drawn:
                params[k] = study.vary[k].draw(rng)
            out.append({k: params[k] for k in keys})
    return out


def load_study(path: str | Path) -> StudyPlan:
    """Read and validate a study file, its base scenario and every run's scenario keys."""
    p = Path(path)
    data = read_toml(p, "study")
    try:
        study = Study.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_errors(str(p), err, Study)) from None
    base_arg = study.base
    rel = p.parent / base_arg
    try:
        base = load_scenario(rel if rel.is_file() else resolve_scenario(base_arg))
    except NhmmError as err:
        raise ScenarioError(f"{p}: key 'base' = {base_arg!r}: {err}") from None
    laws = law_table(study)
    grid = math.prod(len(v.values) for v in study.vary.values() if v.values is not None)
    total = grid * study.samples * len(laws) * len(study.plants)
    if total > MAX_RUNS:
        raise ScenarioError(
            f"{p}: key 'samples' = {study.samples}: {total} runs planned (grid {grid} × samples "
            f"× {len(laws)} laws × {len(study.plants)} plants); a study is at most "
            f"{MAX_RUNS}"
        )
    sets = parameter_sets(study)
    scenarios, python_laws, holds = {}, {}, {}
    for label, given in laws.items():
        given_, holds[label] = split_hold(given, str(p), label)
        over, python_laws[label] = split_laws(given_, str(p), label)
        scenarios[label] = base.with_overrides(over, source=f"{p}: key 'laws.{label}'")
        check_hold(scenarios[label], holds[label], str(p), label)
    if sets:  # the first parameter set on each law: a bad key or value fails here, named
        for label, sc in scenarios.items():
            try:
                sc.with_overrides(sets[0])
            except ScenarioError as err:
                raise ScenarioError(f"{p}: key 'vary' on law '{label}': {err}") from None
    runs = plan_runs(study, sets, list(laws))
    return StudyPlan(study, p, base, scenarios, runs, python_laws, holds)


def plan_runs(study: Study, sets: list[dict[str, Any]], laws: list[str]) -> list[Run]:
    """Every run, in the study's ``order`` (outermost first); indices in that order."""
    axes: dict[str, list[Any]] = {
        "sample": list(range(len(sets))),
        "law": laws,
        "plant": list(study.plants),
    }
    runs: list[Run] = []
    for combo in itertools.product(*(axes[k] for k in study.order)):
        at = dict(zip(study.order, combo, strict=True))
        runs.append(Run(len(runs), at["sample"], at["law"], at["plant"], sets[at["sample"]]))
    return runs


__all__ = [
    "Run",
    "Study",
    "StudyPlan",
    "Vary",
    "law_table",
    "load_study",
    "noise_seed",
    "parameter_sets",
]
