"""Named indices into the robot's compiled MuJoCo model (dm_control's ``index`` job).

Everything the plant addresses in qpos, qvel, geoms, bodies and actuators is
looked up here once, by the MJCF names of ``models/`` (``left_wheel``,
``ncs_arm/gear1_ball``, ...).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nhmm.model import RobotModel

ETA2_ROWS = (
    "gear1_input_wheel",
    "gear1_cos_wheel",
    "gear1_sin_wheel",
    "joint2",
    "gear2_input_wheel",
    "gear2_cos_wheel",
    "gear2_sin_wheel",
    "joint3",
)
"""The arm dofs η2 drives, in the order of the rows of G that
:mod:`nhmm.plants.mujoco.admissible` fills."""
WHEEL, GEAR = 1, 2
"""Labels of :attr:`ModelIndex.part`: a platform wheel's geom, a gear ball or wheel geom."""


class ModelIndex:
    """Named indices into the compiled robot model (never magic integers).

    Args:
        rm: The compiled model (platform, arm, or both).
    """

    def __init__(self, rm: RobotModel) -> None:
        m = rm.model
        self.m = m
        p = rm.arm_prefix
        self.prefix = p
        self.has_platform = rm.has_platform
        self.has_arm = rm.has_arm
        if rm.has_platform:
            root = m.joint("chassis_root")
            self.root_q = int(root.qposadr[0])
            self.root_v = int(root.dofadr[0])
            self.chassis = m.body("chassis").id
            self.wheels = [m.joint(n) for n in ("left_wheel", "right_wheel")]
            self.wheel_q = [int(j.qposadr[0]) for j in self.wheels]
            self.wheel_v = [int(j.dofadr[0]) for j in self.wheels]
            self.wheel_bodies = [m.body(n).id for n in ("left_wheel", "right_wheel")]
            self.wheel_geoms = [m.geom(n).id for n in ("left_wheel", "right_wheel")]
            self.wheel_radius = float(m.geom("left_wheel").size[0])
            self.half_track = float(abs(m.body("left_wheel").pos[1]))
            self.wheel_act = [m.actuator(n).id for n in ("left_wheel", "right_wheel")]
        if rm.has_arm:
            qadr = {m.joint(j).name.removeprefix(p): int(m.jnt_qposadr[j]) for j in range(m.njnt)}
            vadr = {m.joint(j).name.removeprefix(p): int(m.jnt_dofadr[j]) for j in range(m.njnt)}
            self.jq = qadr.__getitem__  # arm joint name -> qpos address (looked up once)
            self.jv = vadr.__getitem__  # arm joint name -> dof address
            self.joint_q = [self.jq(f"joint{i}") for i in (1, 2, 3)]
            self.joint_v = [self.jv(f"joint{i}") for i in (1, 2, 3)]
            self.ball_radius = float(m.geom(p + "gear1_ball").size[0])
            self.gear_wheel_radius = float(m.geom(p + "gear1_input_wheel").size[0])
            # clearance between ball and wheel surfaces at slide q = 0 (from the model at qpos0)
            d0 = mujoco.MjData(m)
            mujoco.mj_kinematics(m, d0)
            self.gap = {}
            for i in (1, 2):
                ball = d0.xpos[m.body(p + f"gear{i}_ball").id]
                for w in ("input", "cos", "sin"):
                    slider = d0.xpos[m.body(p + f"gear{i}_{w}_slider").id]
                    dist = float(np.linalg.norm(slider - ball))
                    self.gap[(i, w)] = dist - self.ball_radius - self.gear_wheel_radius
            self.slide_q = np.array(
                [self.jq(f"gear{i}_{w}_slide") for i in (1, 2) for w in ("input", "cos", "sin")]
            )
            self.slide_gap = np.array(
                [self.gap[(i, w)] for i in (1, 2) for w in ("input", "cos", "sin")]
            )
            self.eta2_rows = np.array([self.jv(j) for j in ETA2_ROWS])
            self.ball_q = [self.jq(f"gear{i}_ball") for i in (1, 2)]
            self.ball_v = [self.jv(f"gear{i}_ball") for i in (1, 2)]
            self.arm_act = [m.actuator(p + n).id for n in ("joint1", "gear1_input")]
            self.gear_geoms = {m.geom(p + f"gear{i}_ball").id for i in (1, 2)}
            self.gear_geoms |= {
                m.geom(p + f"gear{i}_{w}_wheel").id for i in (1, 2) for w in ("input", "cos", "sin")
            }
        self.part = np.zeros(m.ngeom, dtype=np.int8)
        """Per geom: WHEEL (platform wheel), GEAR (gear ball or wheel) or 0."""
        if rm.has_platform:
            self.part[self.wheel_geoms] = WHEEL
        if rm.has_arm:
            self.part[list(self.gear_geoms)] = GEAR
        self.wheel_mask = self.part == WHEEL
        self.rolling_bodies: set[int] = set(self.wheel_bodies) if rm.has_platform else set()
        """Bodies whose contacts roll (platform wheels, gear wheels): the compensator's."""
        if rm.has_arm:
            self.rolling_bodies |= {
                m.body(p + f"gear{i}_{w}_wheel").id for i in (1, 2) for w in ("input", "cos", "sin")
            }
