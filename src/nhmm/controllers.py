"""The kinematic controllers a scenario describes (ζr laws for the platform and the arm).

Each part's ``controller`` table names a registered law (:mod:`nhmm.control.registry`),
which builds itself from its config and the part's :class:`PartSetup`; a law given in
Python (``nhmm.simulate(..., platform_law=f)``) takes the table's place. No law is named
here: a new law is its module (config, law, ``@law`` builder) and its test.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Any

import numpy as np

from nhmm.control.base import Hold, PartController, RobotController
from nhmm.control.governor import PARTS, GovernedController, GovernorLimits
from nhmm.control.protocol import ChainedLaw, QLaw, as_part_controller
from nhmm.control.registry import PartSetup, lookup
from nhmm.errors import ControllerSetupError, ScenarioError
from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.scenario import Scenario
from nhmm.state import NQ, Q

SAMPLED_PLANTS = ("mujoco",)
"""Plants that sample the laws every control_dt (the others integrate them continuously)."""


def initial_q(sc: Scenario) -> np.ndarray:
    """Configuration at t = 0, shape (8,); parts the scenario lacks sit at zero."""
    q = np.zeros(NQ)
    if sc.platform is not None:
        q[Q.X : Q.THETA + 1] = sc.platform.start
    if sc.arm is not None:
        q[Q.THETA1 : Q.THETA3 + 1] = sc.arm.start_rad
        q[Q.PHI] = sc.arm.phi_start
    return q


def part_setup(sc: Scenario, part: str, plant: str | None = None) -> PartSetup:
    """What the law of ``part`` is built with: its start and target, the robot, the plant."""
    plant = sc.plant if plant is None else plant
    if part == "platform":
        assert sc.platform is not None
        start, target = tuple(sc.platform.start), tuple(sc.platform.target)
    else:
        assert sc.arm is not None
        start = (*sc.arm.start_rad, sc.arm.phi_start)
        target = (*sc.arm.target_rad, sc.arm.phi_target)
    return PartSetup(
        part,  # type: ignore[arg-type]
        start,
        target,
        GearRatios(sc.robot.a2, sc.robot.a3),
        plant,
        plant in SAMPLED_PLANTS,
        sc.integration.control_dt or sc.integration.dt,
        sc.dynamics.Km,
    )


def build_part(sc: Scenario, part: str, plant: str | None = None, law: Any = None) -> Any:
    """The law of ``part`` (:class:`Hold` if the scenario lacks the part): ``law`` if given
    (a callable ``f(t, x)``, an ``nhmm.ChainedLaw``, an ``nhmm.QLaw`` or a part
    controller), else the registered law the part's ``controller`` table names.
    """
    section = sc.platform if part == "platform" else sc.arm
    if section is None:
        if law is not None:
            raise ControllerSetupError(f"a {part} law was given but the scenario has no [{part}]")
        return Hold()
    setup = part_setup(sc, part, plant)
    if law is not None:
        return as_part_controller(law, setup)
    cfg = section.controller
    return lookup(cfg.kind, part).make(cfg, setup)


def build_platform(sc: Scenario, plant: str | None = None, law: Any = None) -> PartController:
    """The platform's law (:func:`build_part`)."""
    return build_part(sc, "platform", plant, law)


def build_arm(sc: Scenario, plant: str | None = None, law: Any = None) -> PartController:
    """The arm's law (:func:`build_part`)."""
    return build_part(sc, "arm", plant, law)


def build_controller(
    sc: Scenario, plant: str | None = None, *, platform_law: Any = None, arm_law: Any = None
) -> RobotController:
    """The robot's kinematic controller described by the scenario, for ``plant`` (default
    the scenario's): governed (:class:`GovernedController`) where ``[governor]`` says so.
    ``platform_law`` / ``arm_law``: a law given in Python in place of the part's table.

    Raises:
        ScenarioError: A law cannot be built with the scenario's values (gain condition,
            eigenvalue count, ill-conditioned plan, ...); names the scenario and the key.
    """
    part = "platform.controller"
    plant = sc.plant if plant is None else plant
    try:
        platform = build_platform(sc, plant, platform_law)
        part = "arm.controller"
        arm = build_arm(sc, plant, arm_law)
        part = "governor"
        time_ref = platform_law is None and _time_reference(sc)
        return governed(sc, plant, RobotController(platform, arm), time_ref)
    except (ControllerSetupError, ArithmeticError, np.linalg.LinAlgError) as err:
        raise ScenarioError(f"scenario '{sc.name}': key '{part}': {err}") from None


def _time_reference(sc: Scenario) -> bool:
    """The platform's law follows a reference in time (circle tracking)."""
    return (
        sc.platform is not None and lookup(sc.platform.controller.kind, "platform").time_reference
    )


def governor_enabled(sc: Scenario, plant: str, time_reference: bool | None = None) -> bool:
    """Whether λ is chosen online: ``governor.enabled``, by default on for the mujoco plant
    under the exact linearization unless the platform's law follows a reference in time
    (circle tracking; ``time_reference``, default from the scenario's law) and
    ``governor.arm_alone`` is false. With such a platform the arm alone is governed
    (:func:`governed`).
    """
    g = sc.governor
    if g.lambda_fixed is not None:
        return False
    circle = _time_reference(sc) if time_reference is None else time_reference
    if g.enabled is None:
        return (
            plant in SAMPLED_PLANTS
            and sc.dynamics.controller == "exact_linearization"
            and (not circle or g.arm_alone)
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
    return g.enabled


def governed(
    sc: Scenario, plant: str, inner: RobotController, time_reference: bool | None = None
) -> RobotController:
    """``inner`` on the governor's clock where ``[governor]`` asks it; else ``inner``. With a
    platform that follows a reference in time (circle tracking) the arm alone is on the
    clock: the platform keeps the run's time (:mod:`nhmm.control.governor`).
    """
    g = sc.governor
    circle = _time_reference(sc) if time_reference is None else time_reference
    # a reference in time keeps the run's clock: only the arm is re-timed
    parts = ("arm",) if circle else PARTS
    if g.lambda_fixed is not None:
        return GovernedController.around(inner, g.lambda_fixed, None, parts)
    if governor_enabled(sc, plant, time_reference):
        limits = GovernorLimits(g.rate, g.lambda_min, g.brake, g.lambda_start)
        return GovernedController.around(inner, 1.0, limits, parts)
    return inner


def laws_from_options(platform: str | None, arm: str | None) -> dict[str, Any]:
    """``nhmm run --platform-law / --arm-law module:name`` as simulate's laws; the module is
    looked for on the path and in the current directory (as ``python -m`` would).
    """
    import os
    import sys

    if (platform or arm) and os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    given = {"platform": platform, "arm": arm}
    return {f"{k}_law": law_from_spec(v, f"--{k}-law") for k, v in given.items() if v}


def law_from_spec(spec: str, what: str = "law") -> Any:
    """The Python law ``"module:name"`` names (``name`` may be dotted): a callable
    ``f(t, x) -> (u1, u2)``, an ``nhmm.ChainedLaw`` / ``nhmm.QLaw`` instance or a part
    controller as it is, or a ChainedLaw / QLaw subclass, built with no arguments.

    Raises:
        ScenarioError: ``spec`` is not ``module:name``, or the module or name is missing;
            ``what`` says where it was given (``--platform-law``, a study key).
    """
    mod_name, sep, attr = spec.partition(":")
    if not (sep and mod_name and attr):
        raise ScenarioError(f"{what} = {spec!r}: expected module:name, e.g. mylaws:platform_law")
    try:
        obj: Any = importlib.import_module(mod_name)
    except ImportError as err:
        raise ScenarioError(f"{what} = {spec!r}: cannot import {mod_name!r}: {err}") from None
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ScenarioError(f"{what} = {spec!r}: {mod_name!r} has no {attr!r}")
        obj = getattr(obj, part)
    if inspect.isclass(obj) and issubclass(obj, ChainedLaw | QLaw):
        obj = obj()
    if not callable(obj) and not isinstance(obj, ChainedLaw | QLaw | PartController):
        raise ScenarioError(f"{what} = {spec!r}: {obj!r} is not a law")
    return obj
