"""The keys of the two correcting laws and their registration.

``ncs_correcting`` and ``astolfi_correcting``: the laws are :mod:`nhmm.control.ncs_correcting` and
:mod:`nhmm.control.astolfi_correcting`; their shared correction keys are
:class:`CorrectionKeys`. (Kept apart from those modules only for their length.)
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from nhmm.config_types import LawConfig, Rng, StrictNum
from nhmm.control.astolfi import AstolfiLaw
from nhmm.control.astolfi_correcting import AstolfiCorrecting
from nhmm.control.ncs_correcting import CorrectingNCS, Corrector
from nhmm.control.registry import PartSetup, law


class CorrectionKeys(LawConfig):
    """The keys of the correcting plans (nhmm.control.ncs_correcting.Corrector)."""

    T_correct: Annotated[StrictNum, Rng(1e-3, 100.0)] = Field(
        default=0.5,
        description="duration of each correction [s]; on mujoco a 0.5 s correction ends "
        "with the arm still moving, 2 s (the bundled scenarios) at rest (docs/arm_hold.md)",
    )
    ki: Annotated[StrictNum, Rng(0.0, 1.0)] = Field(
        default=0.5, description="integral gain of the corrections' aim on θ2, θ3 [-]"
    )
    d_max: Annotated[StrictNum, Rng(0.0, 3.0)] = Field(
        default=0.3, description="largest pre-move of φ a correction considers [rad]"
    )
    tolerance: Annotated[StrictNum, Rng(0.0, 1.0)] = Field(
        default=0.0,
        description="dead-band [rad]: hold once max |θ − θ*| <= tolerance (or once a "
        "correction fails to halve the error), correct again beyond 2× that",
    )
    rate_max: Annotated[StrictNum, Rng(1e-3, 1e3)] | None = Field(
        default=None,
        description="largest chained input rate of a correction segment (longer segments "
        "where needed) [rad/s]; default no limit",
    )

    def corrector(self, setup: PartSetup) -> Corrector:
        """The :class:`Corrector` these keys describe, for the arm of ``setup``."""
        rate = float("inf") if self.rate_max is None else self.rate_max
        t = setup.target
        return Corrector(
            setup.ratios, (t[0], t[1], t[2]), self.T_correct, self.ki, self.d_max,
            self.tolerance, rate,
        )  # fmt: skip


class NCSCorrectingConfig(CorrectionKeys):
    """NCS plan, then correcting plans from the measured state (nhmm.control.ncs_correcting)."""

    kind: Literal["ncs_correcting"]
    T: Annotated[StrictNum, Rng(1e-3, 1e4)] = Field(description="horizon of the first plan [s]")


@law("ncs_correcting", part="arm", config=NCSCorrectingConfig)
def build_ncs_correcting(cfg: NCSCorrectingConfig, setup: PartSetup) -> CorrectingNCS:
    """An NCS plan, then short correcting plans from the measured state."""
    start = setup.start
    q0 = (start[0], start[1], start[2], start[3])
    return CorrectingNCS(q0, setup.target[3], cfg.T, cfg.corrector(setup))


class AstolfiCorrectingConfig(CorrectionKeys):
    """Astolfi while |x1| > x1_switch, then correcting plans (nhmm.control.astolfi_correcting)."""

    kind: Literal["astolfi_correcting"]
    k: Annotated[StrictNum, Rng(1e-3, 1e3)] = Field(description="gain of u1 = -k x1 [1/s]")
    eigenvalues: (
        Annotated[list[Annotated[StrictNum, Rng(-1e3, -1e-6)]], Field(max_length=8)] | None
    ) = Field(default=None, description="spectrum of Λ; default all -2")
    x1_switch: Annotated[StrictNum, Rng(1e-4, 10.0)] = Field(
        default=0.7,
        description="|x1| = |φ − φ*| at which Astolfi hands over to the corrections [rad]",
    )
    rate_max: Annotated[StrictNum, Rng(1e-3, 1e3)] | None = Field(
        default=0.5,
        description="largest chained input rate of a correction segment [rad/s]: the first "
        "correction starts far off (none: no limit)",
    )


@law("astolfi_correcting", part="arm", config=AstolfiCorrectingConfig)
def build_astolfi_correcting(cfg: AstolfiCorrectingConfig, setup: PartSetup) -> AstolfiCorrecting:
    """Astolfi far from the target, then the correcting plans of ncs_correcting."""
    law_ = AstolfiLaw.from_poles(4, cfg.k, cfg.eigenvalues)
    return AstolfiCorrecting(setup.target[3], law_, cfg.corrector(setup), cfg.x1_switch)
