"""The JSON Schemas nhmm registers in its MCAP files (Foxglove's well-known names, and nhmm's).

``foxglove.FrameTransforms`` and ``foxglove.SceneUpdate`` carry the fields
Foxglove's 3D panel reads; the messages follow the official schemas (tested
against the vendored copies in ``tests/foxglove_schemas/``).
"""

from __future__ import annotations

from typing import Any

_VEC3 = {
    "type": "object",
    "properties": {k: {"type": "number"} for k in "xyz"},
}
_QUAT = {
    "type": "object",
    "properties": {k: {"type": "number"} for k in "xyzw"},
}
_TIME = {
    "type": "object",
    "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
}
_COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in "rgba"}}
_POSE = {"type": "object", "properties": {"position": _VEC3, "orientation": _QUAT}}
_PRIM: dict[str, Any] = {
    "type": "object",
    "properties": {"pose": _POSE, "size": _VEC3, "color": _COLOR},
}

SCENE_UPDATE_SCHEMA = {
    "title": "foxglove.SceneUpdate",
    "type": "object",
    "properties": {
        "deletions": {"type": "array", "items": {"type": "object"}},
        "entities": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "timestamp": _TIME,
                    "frame_id": {"type": "string"},
                    "id": {"type": "string"},
                    "lifetime": _TIME,
                    "frame_locked": {"type": "boolean"},
                    "cubes": {"type": "array", "items": _PRIM},
                    "spheres": {"type": "array", "items": _PRIM},
                    "cylinders": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "properties": {
                                **_PRIM["properties"],
                                "bottom_scale": {"type": "number"},
                                "top_scale": {"type": "number"},
                            },
                        },
                    },
                },
            },
        },
    },
}


def numbers_schema(title: str, keys: list[str], units: dict[str, str]) -> dict[str, Any]:
    """A JSON schema for an object of number fields ``keys``, each with its unit from ``units``."""
    return {
        "title": title,
        "type": "object",
        "properties": {
            "t": {"type": "number", "description": "simulation time [s]"},
            **{k: {"type": "number", "description": units.get(k, "")} for k in keys},
        },
    }


ZETA_UNITS = {"v": "[m/s]", "omega": "[rad/s]", "eta1": "[rad/s]", "eta2": "[rad/s]"}
ZETA_DOT_UNITS = {"v": "[m/s^2]", "omega": "[rad/s^2]", "eta1": "[rad/s^2]", "eta2": "[rad/s^2]"}


ERROR_UNITS = {
    "platform_position_m": "distance of the platform to its target [m]",
    "platform_heading_rad": "|heading − target heading|, wrapped [rad]",
    "theta1_rad": "θ1 − θ1* [rad]",
    "theta2_rad": "θ2 − θ2* [rad]",
    "theta3_rad": "θ3 − θ3* [rad]",
    "arm_max_joint_rad": "max |θi − θi*| over the three joints [rad]",
}
"""The ``/errors`` fields (:func:`nhmm.targets.errors`)."""

SLIP_UNITS = {
    "platform_lateral_mps": "largest lateral slip speed of a drive wheel [m/s]",
    "platform_longitudinal_mps": "largest longitudinal slip speed of a drive wheel [m/s]",
    "gear_tangential_mps": "largest tangential slip speed of a gear ball contact [m/s]",
    "wheel_friction_use": "largest |f_t| / (μ f_n) of a drive wheel contact [-] (1: slides)",
    "gear_friction_use": "largest |f_t| / (μ f_n) of a gear contact [-] (1: slides)",
    "train_deflection_rad": "largest gear-train equality violation [rad]",
    "constraint_residual": "‖J q̇‖ over the equality and rolling-contact rows [m/s, rad/s]",
}
"""The ``/slip`` fields (:class:`nhmm.plants.mujoco.slip.SlipMeter`; empty on plants without
contacts and at t = 0)."""


GOVERNOR_UNITS = {
    "lambda": "the governor's λ: the command is λ ζr on the law's clock [-] (0 < λ <= 1)",
    "lambda_dot": "λ̇ over the control step [1/s]",
    "clock_s": "the law's clock s, ṡ = λ [s]",
}
"""The ``/governor`` fields (:mod:`nhmm.control.governor`; empty for an ungoverned run)."""


def described_schema(title: str, fields: dict[str, str], description: str) -> dict[str, Any]:
    """A JSON Schema of an object of numbers: ``t`` [s] and the named fields."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {
            "t": {"type": "number", "description": "simulation time [s]"},
            **{k: {"type": "number", "description": d} for k, d in fields.items()},
        },
        "required": ["t"],
        "additionalProperties": False,
    }


def torque_schema(motors: list[str]) -> dict[str, Any]:
    """``nhmm.Torque``: ``motors``, one ``{name, torque_Nm}`` per motor of the plant.

    An array of named entries, not a field per motor: actuator names hold "/"
    (``ncs_arm/joint1``), which Foxglove's message-path syntax cannot name as a field;
    a filter can: ``/control/torque.motors[:]{name=="ncs_arm/joint1"}.torque_Nm``.
    """
    return {
        "title": "nhmm.Torque",
        "description": "Motor torques over the last step (none on the kinematic plant).",
        "type": "object",
        "properties": {
            "t": {"type": "number", "description": "simulation time [s]"},
            "motors": {
                "type": "array",
                "description": "one entry per motor of the plant: its name and torque [N m]",
                "items": {
                    "type": "object",
                    "properties": {
                        "name": {"type": "string", "enum": list(motors)},
                        "torque_Nm": {
                            "type": "number",
                            "description": "torque of the motor over the last step [N m]",
                        },
                    },
                    "required": ["name", "torque_Nm"],
                    "additionalProperties": False,
                },
            },
        },
        "required": ["t", "motors"],
        "additionalProperties": False,
    }
