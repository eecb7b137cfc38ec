"""The kinematic controllers a scenario describes (ζr laws for the platform and the arm).

This is where scenario configs become law objects; a new law gets its config
in :mod:`nhmm.scenario` and its branch here.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nhmm.control.astolfi import Astolfi, AstolfiLaw
from nhmm.control.astolfi_correcting import AstolfiCorrecting
from nhmm.control.astolfi_restarts import SAMPLED_FLOOR, RestartingAstolfi
from nhmm.control.base import Hold, PartController, RobotController
from nhmm.control.governor import GovernedController, GovernorLimits
from nhmm.control.ncs_correcting import CorrectingNCS, Corrector
from nhmm.control.ncs_iterative import IterativeNCS
from nhmm.control.ncs_polynomial import NCSPolynomial
from nhmm.control.tracking import CircleTracking
from nhmm.control.zhang_hirschorn import ZhangHirschorn, sampled_band_gain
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
    cfg: AstolfiConfig | NCSPolynomialConfig, chart: ChainedChart, q0: Any, plant: str
) -> PartController:
    if isinstance(cfg, AstolfiConfig):
        law = AstolfiLaw.from_poles(chart.n, cfg.k, cfg.eigenvalues, x1_deadband=cfg.x1_deadband)
        if cfg.restarts == 0:
            return Astolfi(chart, law)
        floor = cfg.restart_floor
        if floor is None:
            floor = SAMPLED_FLOOR if plant in SAMPLED_PLANTS else 0.0
        return RestartingAstolfi(
            chart, law, cfg.restarts, cfg.restart_x1, cfg.eigenvalues, floor=floor
        )
    return NCSPolynomial(chart, tuple(q0), cfg.T, cfg.timing)


SAMPLED_PLANTS = ("mujoco",)
"""Plants that sample the laws every control_dt (the others integrate them continuously)."""


def build_controller(sc: Scenario, plant: str | None = None) -> RobotController:
    """The robot's kinematic controller described by the scenario, for ``plant`` (default
    the scenario's): governed (:class:`GovernedController`) where ``[governor]`` says so.

    Raises:
        ScenarioError: A law cannot be built with the scenario's values (gain condition,
            eigenvalue count, ill-conditioned plan, ...); names the scenario and the key.
    """
    part = "platform.controller"
    plant = sc.plant if plant is None else plant
    try:
        platform = build_platform(sc, plant)
        part = "arm.controller"
        arm = build_arm(sc, plant)
        part = "governor"
        return governed(sc, plant, RobotController(platform, arm))
    except (ControllerSetupError, ArithmeticError, np.linalg.LinAlgError) as err:
        raise ScenarioError(f"scenario '{sc.name}': key '{part}': {err}") from None


def governor_enabled(sc: Scenario, plant: str) -> bool:
    """Whether λ is chosen online: ``governor.enabled``, by default on for the mujoco plant
    under the exact linearization unless the platform tracks a circle (a reference in time)."""
    g = sc.governor
    if g.lambda_fixed is not None:
        return False
    circle = sc.platform is not None and isinstance(sc.platform.controller, CircleConfig)
    if g.enabled is None:
        return (
            plant in SAMPLED_PLANTS
            and sc.dynamics.controller == "exact_linearization"
            and (not circle)
        )
    if g.enabled:
        if plant not in SAMPLED_PLANTS:
            raise ControllerSetupError(
                f"enabled = true on the {plant} plant: the governor's limits are the mujoco "
                "plant's motors and contacts; use lambda_fixed for a fixed re-timing here"
            )
        if sc.dynamics.controller != "exact_linearization":
            raise ControllerSetupError(
                "enabled = true needs dynamics.controller = 'exact_linearization' (the "
                "governor predicts that controller's torques)"
            )
        if circle:
            raise ControllerSetupError(
                "enabled = true with the circle tracking law: its reference is a function of "
                "time, which a re-timing would change"
            )
    return g.enabled


def governed(sc: Scenario, plant: str, inner: RobotController) -> RobotController:
    """``inner`` on the governor's clock where ``[governor]`` asks it; else ``inner``."""
    g = sc.governor
    if g.lambda_fixed is not None:
        return GovernedController.around(inner, g.lambda_fixed)
    if governor_enabled(sc, plant):
        limits = GovernorLimits(g.rate, g.lambda_min, g.brake)
        return GovernedController.around(inner, 1.0, limits)
    return inner


def build_platform(sc: Scenario, plant: str | None = None) -> PartController:
    """The platform's law (:class:`Hold` if the scenario has no platform); on a sampled
    plant Zhang-Hirschorn's in-band gain is bounded (:func:`sampled_band_gain`) and
    Astolfi's restarts have a floor (:data:`SAMPLED_FLOOR`)."""
    plant = sc.plant if plant is None else plant
    platform: PartController = Hold()
    if sc.platform is not None:
        p = sc.platform
        c = p.controller
        if isinstance(c, ZhangHirschornConfig):
            band_gain = c.band_gain
            if band_gain is None and plant in SAMPLED_PLANTS:
                h = sc.integration.control_dt or sc.integration.dt
                band_gain = sampled_band_gain(c.k1, c.epsilon, h, sc.dynamics.Km)
            platform = ZhangHirschorn(
                c.k1,
                c.k2,
                c.epsilon,
                p.start,
                p.target,
                allow_gain_violation=c.allow_gain_violation,
                band_gain=band_gain,
            )
        elif isinstance(c, CircleConfig):
            platform = CircleTracking(
                c.center, c.radius, c.speed, c.phase, c.clockwise, c.kx, c.ky, c.ktheta
            )
        else:
            platform = _chained(c, PlatformChart(p.target), p.start, plant)
    return platform


def build_arm(sc: Scenario, plant: str | None = None) -> PartController:
    """The arm's law (:class:`Hold` if the scenario has no arm)."""
    plant = sc.plant if plant is None else plant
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
            arm = _chained(ac, chart, q0, plant)
    return arm
