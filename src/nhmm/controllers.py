"""The kinematic controllers a scenario describes (ζr laws for the platform and the arm).

This is where scenario configs become law objects; a new law gets its config
in :mod:`nhmm.scenario` and its branch here.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nhmm.control.astolfi import Astolfi, AstolfiLaw
from nhmm.control.astolfi_correcting import AstolfiCorrecting
from nhmm.control.astolfi_restarts import RestartingAstolfi
from nhmm.control.base import Hold, PartController, RobotController
from nhmm.control.ncs_correcting import CorrectingNCS, Corrector
from nhmm.control.ncs_iterative import IterativeNCS
from nhmm.control.ncs_polynomial import NCSPolynomial
from nhmm.control.tracking import CircleTracking
from nhmm.control.zhang_hirschorn import ZhangHirschorn
from nhmm.errors import ControllerSetupError, ScenarioError
from nhmm.kinematics.chart import ChainedChart
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart
from nhmm.scenario import (
    AstolfiConfig,
    AstolfiCorrectingConfig,
    CircleConfig,
    NCSCorrectingConfig,
    NCSIterativeConfig,
    NCSPolynomialConfig,
    Scenario,
    ZhangHirschornConfig,
)
from nhmm.state import NQ, Q


def initial_q(sc: Scenario) -> np.ndarray:
    """Configuration at t = 0, shape (8,); parts the scenario lacks sit at zero."""
    q = np.zeros(NQ)
    if sc.platform is not None:
        q[Q.X : Q.THETA + 1] = sc.platform.start
    if sc.arm is not None:
        q[Q.THETA1 : Q.THETA3 + 1] = sc.arm.start_rad
        q[Q.PHI] = sc.arm.phi_start
    return q


def _chained(
    cfg: AstolfiConfig | NCSPolynomialConfig, chart: ChainedChart, q0: Any
) -> PartController:
    if isinstance(cfg, AstolfiConfig):
        law = AstolfiLaw.from_poles(chart.n, cfg.k, cfg.eigenvalues, x1_deadband=cfg.x1_deadband)
        if cfg.restarts == 0:
            return Astolfi(chart, law)
        return RestartingAstolfi(chart, law, cfg.restarts, cfg.restart_x1, cfg.eigenvalues)
    return NCSPolynomial(chart, tuple(q0), cfg.T, cfg.timing)


def build_controller(sc: Scenario) -> RobotController:
    """The robot's kinematic controller described by the scenario.

    Raises:
        ScenarioError: A law cannot be built with the scenario's values (gain condition,
            eigenvalue count, ill-conditioned plan, ...); names the scenario and the key.
    """
    part = "platform.controller"
    try:
        platform = build_platform(sc)
        part = "arm.controller"
        arm = build_arm(sc)
    except (ControllerSetupError, ArithmeticError, np.linalg.LinAlgError) as err:
        raise ScenarioError(f"scenario '{sc.name}': key '{part}': {err}") from None
    return RobotController(platform, arm)


def build_platform(sc: Scenario) -> PartController:
    """The platform's law (:class:`Hold` if the scenario has no platform)."""
    platform: PartController = Hold()
    if sc.platform is not None:
        p = sc.platform
        c = p.controller
        if isinstance(c, ZhangHirschornConfig):
            platform = ZhangHirschorn(
                c.k1,
                c.k2,
                c.epsilon,
                p.start,
                p.target,
                allow_gain_violation=c.allow_gain_violation,
            )
        elif isinstance(c, CircleConfig):
            platform = CircleTracking(
                c.center, c.radius, c.speed, c.phase, c.clockwise, c.kx, c.ky, c.ktheta
            )
        else:
            platform = _chained(c, PlatformChart(p.target), p.start)
    return platform


def build_arm(sc: Scenario) -> PartController:
    """The arm's law (:class:`Hold` if the scenario has no arm)."""
    ratios = GearRatios(sc.robot.a2, sc.robot.a3)
    arm: PartController = Hold()
    if sc.arm is not None:
        a = sc.arm
        ac = a.controller
        q0 = (*a.start_rad, a.phi_start)
        if isinstance(ac, NCSCorrectingConfig | AstolfiCorrectingConfig):
            rate = float("inf") if ac.rate_max is None else ac.rate_max
            corrector = Corrector(
                ratios, a.target_rad, ac.T_correct, ac.ki, ac.d_max, ac.tolerance, rate
            )
            if isinstance(ac, NCSCorrectingConfig):
                arm = CorrectingNCS(q0, a.phi_target, ac.T, corrector)
            else:
                law = AstolfiLaw.from_poles(4, ac.k, ac.eigenvalues)
                arm = AstolfiCorrecting(a.phi_target, law, corrector, ac.x1_switch)
        elif isinstance(ac, NCSIterativeConfig):
            arm = IterativeNCS(
                ratios, a.target_rad, q0, a.phi_target, ac.T, ac.plans, ac.tolerance, ac.timing
            )
        else:
            chart = ArmChart(ratios, (*a.target_rad, a.phi_target))
            arm = _chained(ac, chart, q0)
    return arm
