r"""The ``mujoco`` plant: full MuJoCo physics, rolling enforced by contacts only.

Wheels roll on the floor and the gear balls roll on their wheels through
frictional contacts (elliptic cones, impratio 10, NoSlip); the gear trains
are joint equalities. Nothing assumes rolling: slip and constraint
violation are measured every physics step (:class:`SlipMeter`).

Coordinates (paper): (x, y, θ) from the chassis free joint (the chassis
origin is the axle midpoint); θ1..θ3 the arm joints; φ the angle of gear 2's
cos-wheel; ρ the angle of gear 1's input wheel. ζ = (v, ω, η1, η2) with v the
axle midpoint's speed along the heading, ω the yaw rate, η1 = θ̇1, η2 = ρ̇.

G(q) maps ζ to all nv velocities (chassis, wheel spins, balls, gear wheels,
slides, joints): see :meth:`MujocoPlant.G`. The gear factors use the
contact radii that the current slide positions give (a wheel pressed into
the ball by its preload touches at R − pen/2), so that every contact and
equality row J of MuJoCo satisfies J G = 0 to rounding.

Until the dynamic controller exists, motors are driven by a PI velocity
servo per motor on the joint rates that ζr asks for (:class:`ServoGains`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from math import atan2, cos, sin

import mujoco
import numpy as np

from nhmm.control.base import RobotController
from nhmm.control.dynamic import ExactLinearization, Starred, actuator_moments, starred_terms
from nhmm.errors import NhmmError, SimulationError
from nhmm.kinematics.ncs_arm import GearRatios, check_in_chart
from nhmm.model import Parts, RobotModel, build_model
from nhmm.plants.base import Plant
from nhmm.state import NQ, NZETA, Q, Z


@dataclass(frozen=True)
class ServoGains:
    """PI velocity servo per motor: τ = kp (q̇r − q̇) + ki ∫(q̇r − q̇) dt.

    Defaults keep kp·h/I well below 1 for the model's inertias at h = 0.5 ms
    (explicit torque control of small inertias is unstable otherwise).
    """

    wheel_kp: float = 5.0
    wheel_ki: float = 50.0
    joint1_kp: float = 2.0
    joint1_ki: float = 20.0
    input_kp: float = 0.2
    input_ki: float = 2.0


def yaw_of(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


@dataclass
class SlipStats:
    """Running max and RMS of a slip signal."""

    max_abs: float = 0.0
    sum_sq: float = 0.0
    n: int = 0

    def add(self, values: np.ndarray) -> float:
        """Add a step's values; returns their largest magnitude (0 for none)."""
        vals = values.tolist()  # a handful of numbers: plain floats beat numpy reductions
        if not vals:
            return 0.0
        peak = max(abs(v) for v in vals)
        self.max_abs = max(self.max_abs, peak)
        self.sum_sq += sum(v * v for v in vals)
        self.n += len(vals)
        return peak

    @property
    def rms(self) -> float:
        return (self.sum_sq / self.n) ** 0.5 if self.n else 0.0


@dataclass
class SlipMeter:
    """Slip metrics accumulated over a run (SI units)."""

    lateral: SlipStats = field(default_factory=SlipStats)
    longitudinal: SlipStats = field(default_factory=SlipStats)
    gear: SlipStats = field(default_factory=SlipStats)
    residual_max: float = 0.0
    wheel_friction_use_max: float = 0.0
    """max over steps and wheel contacts of |f_t| / (μ f_n): 1 means the wheel slides."""
    gear_friction_use_max: float = 0.0
    """The same over the ball-on-wheel gear contacts."""
    train_deflection_max: float = 0.0
    """max |violation| of the gear-train joint equalities [rad] (their compliance)."""
    last: dict[str, float] = field(default_factory=dict)
    """The latest step's values (max over wheels / contacts), for recordings."""

    def summary(self) -> dict[str, float]:
        return {
            "platform_lateral_max_mps": self.lateral.max_abs,
            "platform_lateral_rms_mps": self.lateral.rms,
            "platform_longitudinal_max_mps": self.longitudinal.max_abs,
            "platform_longitudinal_rms_mps": self.longitudinal.rms,
            "gear_tangential_max_mps": self.gear.max_abs,
            "gear_tangential_rms_mps": self.gear.rms,
            "constraint_residual_max": self.residual_max,
            "wheel_friction_use_max": self.wheel_friction_use_max,
            "gear_friction_use_max": self.gear_friction_use_max,
            "train_deflection_max_rad": self.train_deflection_max,
        }


_ROW3 = np.array([0, 1, 2])
ARM_FEEDBACK = {
    "joints": "θ2, θ3 from the joint angles (encoders on the links)",
    "gear_wheels": "θ2, θ3 from the gear sin-wheels that drive them (before the trains)",
}
"""Where the arm's kinematic controller reads θ2 and θ3 (``[mujoco] arm_feedback``)."""

MAX_TIMESTEP = 0.001
"""Largest physics step [s]: MuJoCo wants ≥ 2 steps per solref time constant (2 ms here)."""

_ETA2_ROWS = (
    "gear1_input_wheel",
    "gear1_cos_wheel",
    "gear1_sin_wheel",
    "joint2",
    "gear2_input_wheel",
    "gear2_cos_wheel",
    "gear2_sin_wheel",
    "joint3",
)
"""The arm dofs η2 drives, in the order of the rows of G that :meth:`MujocoPlant.G` fills."""
_WHEEL, _GEAR = 1, 2
"""Labels of :attr:`_Names.part`: a platform wheel's geom, a gear ball or wheel geom."""


class _Names:
    """Named indices into the model (never magic integers)."""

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
            # clearance between ball and wheel surfaces at slide q = 0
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
            self.eta2_rows = np.array([self.jv(j) for j in _ETA2_ROWS])
            self.ball_q = [self.jq(f"gear{i}_ball") for i in (1, 2)]
            self.ball_v = [self.jv(f"gear{i}_ball") for i in (1, 2)]
            self.arm_act = [m.actuator(p + n).id for n in ("joint1", "gear1_input")]
            self.gear_geoms = {m.geom(p + f"gear{i}_ball").id for i in (1, 2)}
            self.gear_geoms |= {
                m.geom(p + f"gear{i}_{w}_wheel").id for i in (1, 2) for w in ("input", "cos", "sin")
            }
        self.part = np.zeros(m.ngeom, dtype=np.int8)
        """Per geom: _WHEEL (platform wheel), _GEAR (gear ball or wheel) or 0."""
        if rm.has_platform:
            self.part[self.wheel_geoms] = _WHEEL
        if rm.has_arm:
            self.part[list(self.gear_geoms)] = _GEAR
        self.wheel_mask = self.part == _WHEEL
        self.rolling_bodies = set(getattr(self, "wheel_bodies", []))
        if rm.has_arm:
            self.rolling_bodies |= {
                m.body(p + f"gear{i}_{w}_wheel").id for i in (1, 2) for w in ("input", "cos", "sin")
            }


_UNSTABLE = [
    int(w)
    for w in (
        mujoco.mjtWarning.mjWARN_BADQPOS,
        mujoco.mjtWarning.mjWARN_BADQVEL,
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADCTRL,
    )
]
"""MuJoCo's warnings for a diverged state or control (it resets or zeroes and goes on)."""


def _unstable_count(d: mujoco.MjData) -> int:
    return sum(d.warning[w].number for w in _UNSTABLE)


@dataclass(frozen=True)
class Contacts:
    """The current contacts' geoms, efc addresses, usable mask and frames (read once a step)."""

    geom: np.ndarray
    adr: np.ndarray
    ok: np.ndarray
    frame: np.ndarray

    @classmethod
    def of(cls, d: mujoco.MjData) -> Contacts:
        ncon = d.ncon
        con = d.contact
        adr = con.efc_address[:ncon]
        return cls(con.geom[:ncon], adr, (con.dim[:ncon] >= 3) & (adr >= 0), con.frame[:ncon])


class MujocoPlant(Plant):
    """Full MuJoCo simulation of the robot (or of one part)."""

    name = "mujoco"

    def __init__(
        self,
        ratios: GearRatios,
        parts: Parts = Parts.BOTH,
        *,
        servo: ServoGains | None = None,
        compensate: bool = True,
        dynamic: ExactLinearization | None = None,
        arm_feedback: str = "joints",
        timestep: float | None = None,
    ) -> None:
        if arm_feedback not in ARM_FEEDBACK:
            raise NhmmError(f"arm_feedback {arm_feedback!r}: allowed are {list(ARM_FEEDBACK)}")
        self.arm_feedback = arm_feedback
        self.ratios = ratios
        self.robot = build_model(parts, ratios)
        self.model = self.robot.model
        if timestep is not None:
            if not (0.0 < timestep <= MAX_TIMESTEP):
                raise NhmmError(
                    f"timestep {timestep!r} s: allowed is 0 < timestep <= {MAX_TIMESTEP} s (two "
                    "steps per 2 ms solref time constant of the contacts and gear trains)"
                )
            self.model.opt.timestep = timestep
        self.data = mujoco.MjData(self.model)
        self.n = _Names(self.robot)
        self.servo = servo or ServoGains()
        self.compensate = compensate
        self.dynamic = dynamic
        self.active = ([Z.V, Z.OMEGA] if self.n.has_platform else []) + (
            [Z.ETA1, Z.ETA2] if self.n.has_arm else []
        )
        """The auxiliary velocities this model has, in the order of its motors."""
        self.slip = SlipMeter()
        self._mkey: tuple[bytes, bytes] | None = None
        self._mrows: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = []
        self._compensator = RollingCompensator(self.model, self.n.rolling_bodies)
        self._integral = np.zeros(4)
        self._motors = self._motor_table()
        self._acts = [a for a, _, _, _ in self._motors]
        self._ctrl_range = [tuple(self.model.actuator_ctrlrange[a]) for a, _, _, _ in self._motors]
        self._settled = self._settle()
        self._B = actuator_moments(self.model, self.data, self._acts)
        self._actuator_names = [self.model.actuator(i).name for i in range(self.model.nu)]
        self._elliptic = self.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._unstable = _unstable_count(self.data)

    # ----- state ---------------------------------------------------------------------------
    def _settle(self) -> dict[str, float]:
        """Static equilibrium of the preloads and of the chassis on the floor, at home.

        0.3 s of steps with q̇ reset to zero each step: the slides and the chassis height
        settle under their forces while nothing is allowed to move off home."""
        m, d, n = self.model, self.data, self.n
        mujoco.mj_resetData(m, d)
        for _ in range(int(0.3 / m.opt.timestep)):
            d.qvel[:] = 0.0
            mujoco.mj_step(m, d)
        out: dict[str, float] = {}
        if n.has_platform:
            out["z"] = float(d.qpos[n.root_q + 2])
        if n.has_arm:
            for i in (1, 2):
                for w in ("input", "cos", "sin"):
                    out[f"slide{i}_{w}"] = float(d.qpos[n.jq(f"gear{i}_{w}_slide")])
        mujoco.mj_resetData(m, d)
        return out

    def reset(self, q0: np.ndarray, zeta0: np.ndarray | None = None) -> None:
        self.set_state(q0, np.zeros(NZETA) if zeta0 is None else np.asarray(zeta0, dtype=float))
        self.slip = SlipMeter()
        self._mkey = None
        self._mrows = []
        self._compensator.reset()
        self._integral[:] = 0.0

    def set_state(self, q: np.ndarray, zeta: np.ndarray) -> None:
        """Set a consistent state: every gear wheel and ball agreeing with q, and q̇ = G(q) ζ."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._set_qpos(q)
        mujoco.mj_kinematics(m, d)
        d.qvel[:] = self.G() @ zeta
        mujoco.mj_forward(m, d)
        self._unstable = _unstable_count(d)

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (xpos, xquat without the world body) of configuration q (for viewers)."""
        self._set_qpos(q)
        return self.body_poses()

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (xpos, xquat without the world body) of the current qpos."""
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.xpos[1:].copy(), self.data.xquat[1:].copy()

    def torques(self) -> dict[str, float]:
        """Motor torques [N m] applied over the last step, by actuator name."""
        return dict(zip(self._actuator_names, self.data.actuator_force.tolist(), strict=True))

    def _set_qpos(self, q: np.ndarray) -> None:
        d, n = self.data, self.n
        if n.has_platform:
            d.qpos[n.root_q : n.root_q + 3] = [q[Q.X], q[Q.Y], self._settled["z"]]
            th = q[Q.THETA]
            d.qpos[n.root_q + 3 : n.root_q + 7] = [cos(th / 2), 0.0, 0.0, sin(th / 2)]
        if n.has_arm:
            check_in_chart(q[Q.THETA1], q[Q.THETA2])
            for i, qa in enumerate(n.joint_q):
                d.qpos[qa] = q[Q.THETA1 + i]
            for i in (1, 2):
                for w in ("input", "cos", "sin"):
                    d.qpos[n.jq(f"gear{i}_{w}_slide")] = self._settled[f"slide{i}_{w}"]
            d.qpos[n.jq("gear1_sin_wheel")] = -q[Q.THETA2] / self.ratios.a2
            d.qpos[n.jq("gear2_sin_wheel")] = -q[Q.THETA3] / self.ratios.a3
            d.qpos[n.jq("gear2_cos_wheel")] = q[Q.PHI]
            d.qpos[n.jq("gear1_input_wheel")] = q[Q.RHO]

    def read_q(self) -> np.ndarray:
        d, n = self.data, self.n
        q = np.zeros(NQ)
        if n.has_platform:
            q[Q.X : Q.Y + 1] = d.qpos[n.root_q : n.root_q + 2]
            q[Q.THETA] = yaw_of(d.qpos[n.root_q + 3 : n.root_q + 7])
        if n.has_arm:
            q[Q.THETA1 : Q.THETA3 + 1] = d.qpos[n.joint_q]
            q[Q.PHI] = d.qpos[n.jq("gear2_cos_wheel")]
            q[Q.RHO] = d.qpos[n.jq("gear1_input_wheel")]
        return q

    @property
    def q_feedback(self) -> np.ndarray:
        """What the kinematic controller is given: q, with θ2, θ3 read at the joints
        (``arm_feedback = "joints"``) or at the gear wheels that drive them through the
        trains, θ2 = −a2 · (gear 1 sin-wheel), θ3 = −a3 · (gear 2 sin-wheel)
        (``"gear_wheels"``; they differ by the trains' deflection)."""
        q = self.read_q()
        if self.arm_feedback == "gear_wheels" and self.n.has_arm:
            d, n = self.data, self.n
            q[Q.THETA2] = -self.ratios.a2 * d.qpos[n.jq("gear1_sin_wheel")]
            q[Q.THETA3] = -self.ratios.a3 * d.qpos[n.jq("gear2_sin_wheel")]
        return q

    def read_zeta(self) -> np.ndarray:
        """ζ from qpos and qvel alone (valid after mj_step2 too, when xmat is a step old)."""
        d, n = self.data, self.n
        z = np.zeros(NZETA)
        if n.has_platform:
            a = n.root_q
            w, x, y, qz = quat = d.qpos[a + 3 : a + 7].tolist()
            th = yaw_of(quat)
            vx, vy, _, wx, wy, wz = d.qvel[n.root_v : n.root_v + 6].tolist()
            z[Z.V] = cos(th) * vx + sin(th) * vy
            # yaw rate: the body angular velocity along world z, i.e. row 3 of R(quat)
            z[Z.OMEGA] = (
                2 * (x * qz - w * y) * wx
                + 2 * (y * qz + w * x) * wy
                + (1 - 2 * (x * x + y * y)) * wz
            )
        if n.has_arm:
            z[Z.ETA1] = d.qvel[n.joint_v[0]]
            z[Z.ETA2] = d.qvel[n.eta2_rows[0]]
        return z

    # ----- admissible velocities ---------------------------------------------------------
    def rolling_radius(self) -> float:
        """Platform wheel radius at the contact point: MuJoCo puts the point mid-penetration,
        so with the axle at height z the wheel rolls on (r + z) / 2."""
        return 0.5 * (self.n.wheel_radius + float(self.data.qpos[self.n.root_q + 2]))

    def _gear_factors(self) -> list[float]:
        """(c_in, f_cos, f_sin) of gear 1, then of gear 2, from the contact radii R − pen/2
        of their three contacts (pen from the slide positions)."""
        n = self.n
        half_pen = 0.5 * (self.data.qpos[n.slide_q] - n.slide_gap)
        rb = (n.ball_radius - half_pen).tolist()
        rw = (n.gear_wheel_radius - half_pen).tolist()
        out: list[float] = []
        for j in (0, 3):  # input, cos, sin of one gear
            c_in = rw[j] / rb[j]
            out += [c_in, rb[j + 1] / rw[j + 1] * c_in, rb[j + 2] / rw[j + 2] * c_in]
        return out

    def _ball_rot(self, i: int) -> np.ndarray:
        d = self.data
        adr = self.n.ball_q[i - 1]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, d.qpos[adr : adr + 4])
        return R.reshape(3, 3)

    def G(self) -> np.ndarray:
        """Admissible velocity basis at the current state, shape (nv, 4): q̇ = G ζ."""
        return self._G_and_Gdot(None)[0]

    def Gdot_zeta(self, zeta: np.ndarray) -> np.ndarray:
        """Ġ ζ at the current state along q̇ = G ζ, shape (nv,)."""
        return self._G_and_Gdot(zeta)[1]

    def _G_and_Gdot(self, zeta: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        m, d, n = self.model, self.data, self.n
        G = np.zeros((m.nv, NZETA))
        gdz = np.zeros(m.nv)
        v, w, e1, e2 = (0.0, 0.0, 0.0, 0.0) if zeta is None else list(map(float, zeta))
        if n.has_platform:
            th = yaw_of(d.qpos[n.root_q + 3 : n.root_q + 7])
            c, s = cos(th), sin(th)
            a = n.root_v
            G[a, Z.V], G[a + 1, Z.V] = c, s
            G[a + 3 : a + 6, Z.OMEGA] = d.xmat[n.chassis, 6:9]  # Rᵀ e_z: world z in the body
            r, b = self.rolling_radius(), n.half_track
            G[n.wheel_v[0], Z.V], G[n.wheel_v[0], Z.OMEGA] = 1 / r, -b / r
            G[n.wheel_v[1], Z.V], G[n.wheel_v[1], Z.OMEGA] = 1 / r, b / r
            gdz[a], gdz[a + 1] = -v * w * s, v * w * c
        if n.has_arm:
            t1, t2 = float(d.qpos[n.joint_q[0]]), float(d.qpos[n.joint_q[1]])
            c1, s1, c2, s2 = cos(t1), sin(t1), cos(t2), sin(t2)
            cin1, fc1, fs1, cin2, fc2, fs2 = self._gear_factors()
            a2, a3 = self.ratios.a2, self.ratios.a3
            # rates per unit η2 (η1 only drives joint 1 and the spin of ball 1), rows in the
            # order of _ETA2_ROWS
            rho2 = fc1 * c1  # gear 2 input = gear 1 cos-wheel
            G[n.joint_v[0], Z.ETA1] = 1.0
            G[n.eta2_rows, Z.ETA2] = (
                1.0,
                fc1 * c1,
                -fs1 * s1,
                a2 * fs1 * s1,
                rho2,
                fc2 * c2 * rho2,
                -fs2 * s2 * rho2,
                a3 * fs2 * s2 * rho2,
            )
            # balls: ω in the parent frame = (carrier rate, -c_in · input rate, 0); qvel: ball frame
            # (Rᵀ w = w_x R[0] + w_y R[1] + w_z R[2] with R[i] the rows of the ball's rotation)
            R1, R2 = self._ball_rot(1), self._ball_rot(2)
            b1, b2 = n.ball_v
            G[b1 : b1 + 3, Z.ETA1] = R1[0]
            G[b1 : b1 + 3, Z.ETA2] = -cin1 * R1[1]
            G[b2 : b2 + 3, Z.ETA2] = (a2 * fs1 * s1) * R2[0] - (cin2 * rho2) * R2[1]
            if zeta is not None:
                t1d = e1
                t2d = a2 * fs1 * s1 * e2
                rho2d = -fc1 * s1 * t1d * e2  # d/dt(rho2) η2 along the motion
                gdz[n.eta2_rows] = (  # d/dt of the rows above, times η2
                    0.0,
                    -fc1 * s1 * t1d * e2,
                    -fs1 * c1 * t1d * e2,
                    a2 * fs1 * c1 * t1d * e2,
                    rho2d,
                    fc2 * (-s2 * t2d * rho2 * e2 + c2 * rho2d),
                    -fs2 * (c2 * t2d * rho2 * e2 + s2 * rho2d),
                    a3 * fs2 * (c2 * t2d * rho2 * e2 + s2 * rho2d),
                )
                # d/dt(Rᵀ ω_parent) = Rᵀ ω̇_parent (the Ṙᵀ term is ω_ball × ω_ball = 0)
                gdz[b1 : b1 + 3] = 0.0
                gdz[b2 : b2 + 3] = (a2 * fs1 * c1 * t1d * e2) * R2[0] - (cin2 * rho2d) * R2[1]
        return G, gdz

    # ----- stepping ------------------------------------------------------------------------
    def substeps(self, dt: float) -> int:
        h = self.model.opt.timestep
        k = round(dt / h)
        if k < 1 or abs(k * h - dt) > 1e-9 * dt:
            raise NhmmError(
                f"the mujoco plant needs its control step {dt} s to be a whole multiple of the "
                f"model timestep {h} s"
            )
        return k

    def _motor_table(self) -> list[tuple[int, int, float, float]]:
        """(actuator, dof, kp, ki) of each motor, in the order of :meth:`_motor_rates`."""
        n, g = self.n, self.servo
        out: list[tuple[int, int, float, float]] = []
        if n.has_platform:
            out += [(n.wheel_act[j], n.wheel_v[j], g.wheel_kp, g.wheel_ki) for j in range(2)]
        if n.has_arm:
            out.append((n.arm_act[0], n.joint_v[0], g.joint1_kp, g.joint1_ki))
            out.append((n.arm_act[1], n.jv("gear1_input_wheel"), g.input_kp, g.input_ki))
        return out

    def _motor_rates(self, zeta: np.ndarray) -> np.ndarray:
        """Joint rates of the four motors (left, right wheel, joint 1, gear 1 input) for ζ."""
        n = self.n
        out: list[float] = []
        if n.has_platform:
            r, b = self.rolling_radius(), n.half_track
            out += [(zeta[Z.V] - b * zeta[Z.OMEGA]) / r, (zeta[Z.V] + b * zeta[Z.OMEGA]) / r]
        if n.has_arm:
            out += [zeta[Z.ETA1], zeta[Z.ETA2]]
        return np.array(out)

    def _servo(self, rate_ref: np.ndarray, h: float) -> None:
        """PI on the motor rates, with conditional integration (no wind-up while saturated)."""
        d = self.data
        for j, (act, dof, kp, ki) in enumerate(self._motors):
            err = rate_ref[j] - d.qvel[dof]
            lo, hi = self._ctrl_range[j]
            tau = kp * err + ki * (self._integral[j] + err * h)
            if lo < tau < hi or (tau >= hi and err < 0) or (tau <= lo and err > 0):
                self._integral[j] += err * h
            d.ctrl[act] = min(max(kp * err + ki * self._integral[j], lo), hi)

    def physics_step(self, rate_ref: np.ndarray, *, measure: bool = True) -> None:
        """One MuJoCo step under the PI servo on motor rates ``rate_ref``."""
        self._physics_step(lambda: self._servo(rate_ref, self.model.opt.timestep), measure)

    def _physics_step(self, control: Callable[[], None] | None, measure: bool = True) -> None:
        """One MuJoCo step: J̇q̇ compensation and ``control`` (which sets ``ctrl``) between
        mj_step1 and mj_step2; then, if ``measure``, the slip metrics of the step.

        A step in which MuJoCo reset a diverged state (its clock went back) or flagged a
        bad value raises :class:`SimulationError`; the flags are read on measured and
        controlled steps, the clock on every step."""
        m, d = self.model, self.data
        t0 = d.time
        mujoco.mj_step1(m, d)
        c = Contacts.of(d) if (measure or self.compensate) else None
        if self.compensate:
            self._compensator(m, d, c)
        if control is not None:
            control()
        mujoco.mj_step2(m, d)
        if d.time <= t0 or (
            (measure or control is not None) and _unstable_count(d) > self._unstable
        ):
            d.time = t0  # MuJoCo may have reset the data; keep the clock at the failed step
            raise SimulationError(
                f"MuJoCo found a non-finite or huge position, velocity, acceleration or control "
                f"in the step from t = {t0:.6g} s (its warning above names it) and would reset "
                "the state and go on; the run stops here"
            )
        if measure:
            assert c is not None
            self.measure(c)

    def starred(self, zeta: np.ndarray) -> Starred:
        """Q*, B*, C*ζ + D* over the active ζ at the current state (after mj_step1/forward)."""
        G, gdz = self._G_and_Gdot(zeta)
        return starred_terms(self.model, self.data, G[:, self.active], gdz, self._acts, self._B)

    def step(self, controller: RobotController, dt: float) -> None:
        """One control step of ``dt``: k = dt / h physics steps with the command held; the
        slip metrics are sampled on the first of them (so at the control rate)."""
        k = self.substeps(dt)
        if self.dynamic is None:
            zr = controller.zeta_ref(self.t, self.q_feedback)
            rates = self._motor_rates(np.asarray(zr))
            for i in range(k):
                self.physics_step(rates, measure=i == 0)
            return

        def torque() -> None:  # the control step: torque held over the k physics steps
            assert self.dynamic is not None
            z = self.read_zeta()
            ref, ref_dot = controller.reference(self.t, self.q_feedback, z)
            a = self.active
            tau = self.dynamic.torque(self.starred(z), z[a], ref[a], ref_dot[a])
            self.data.ctrl[self._acts] = tau

        self._physics_step(torque, True)
        for _ in range(k - 1):
            self._physics_step(None, False)

    def measure(self, c: Contacts) -> None:
        """Accumulate the slip metrics of the step just taken (call after mj_step2).

        Velocities are ``efc_vel`` = J q̇ at the start of the step (mj_step2 leaves it),
        forces ``efc_force`` as the step solved them. With elliptic cones (the models'
        choice) a contact's three rows are its normal and two tangential directions, for
        both. Per wheel: lateral and longitudinal slip of the floor contact and its
        friction-cone use |f_t| / (μ f_n) (1: it slides); per gear contact: tangential
        slip and cone use; the gear trains' deflection (equality violation, rad); and the
        constraint residual ‖J q̇‖ over all equality and rolling-contact rows."""
        d, n, slip = self.data, self.n, self.slip
        last = slip.last
        vel, force = d.efc_vel, d.efc_force
        ne = d.ne
        res_sq = 0.0
        if ne:
            e = vel[:ne]
            res_sq = float(e @ e)
            dev = float(np.abs(d.efc_pos[:ne]).max())
            slip.train_deflection_max = max(slip.train_deflection_max, dev)
            last["train_deflection_rad"] = dev
        for label, sel, rows3, mu in self._measure_rows(c):
            v3 = vel[rows3]
            res_sq += float(np.vdot(v3, v3))
            if label == _WHEEL:
                fr = c.frame[sel]
                # tangential slip velocity in world coordinates, then along the chassis axes
                vt = v3[:, 1, None] * fr[:, 3:6] + v3[:, 2, None] * fr[:, 6:9]
                R = d.xmat[n.chassis]
                last["platform_lateral_mps"] = slip.lateral.add(vt @ R[1::3])
                last["platform_longitudinal_mps"] = slip.longitudinal.add(vt @ R[0::3])
            else:
                last["gear_tangential_mps"] = slip.gear.add(np.hypot(v3[:, 1], v3[:, 2]))
            if self._elliptic:
                f3 = force[rows3]
                use = float(
                    (np.hypot(f3[:, 1], f3[:, 2]) / np.maximum(mu * f3[:, 0], 1e-300)).max()
                )
                if label == _WHEEL:
                    last["wheel_friction_use"] = use
                    slip.wheel_friction_use_max = max(slip.wheel_friction_use_max, use)
                else:
                    last["gear_friction_use"] = use
                    slip.gear_friction_use_max = max(slip.gear_friction_use_max, use)
        res = res_sq**0.5
        slip.residual_max = max(slip.residual_max, res)
        last["constraint_residual"] = res

    def _measure_rows(self, c: Contacts) -> list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
        """(label, contact indices, efc rows (k, 3), friction μ) of the wheel and the gear
        contacts; rebuilt only when the contact set or its efc layout changed."""
        key = (c.geom.tobytes(), c.adr.tobytes())
        if key != self._mkey:
            part = np.where(c.ok, self.n.part[c.geom].max(axis=1), 0)
            self._mrows = [
                (label, sel, c.adr[sel][:, None] + _ROW3, self.data.contact.friction[sel, 0])
                for label in (_WHEEL, _GEAR)
                if (sel := np.flatnonzero(part == label)).size
            ]
            self._mkey = key
        return self._mrows

    @property
    def t(self) -> float:
        return float(self.data.time)

    @property
    def q(self) -> np.ndarray:
        return self.read_q()

    @property
    def zeta(self) -> np.ndarray:
        return self.read_zeta()


class RollingCompensator:
    r"""Add the J̇q̇ term that MuJoCo omits for contacts to the friction rows' reference.

    A rolling contact's tangential rows impose c = J_t q̇ = 0. MuJoCo solves
    J_t q̈ = a_ref with a_ref from J_t q̇ alone, i.e. it drops J̇_t q̇ (the
    centripetal and moving-contact terms): a wheel in a turn then creeps
    sideways by about a_c · timeconst. We restore it as

    .. math:: \dot J_t \dot q \approx (J_t^{(k)} - J_t^{(k-1)})\, \dot q^{(k)} / h,

    the change of each contact's tangential Jacobian rows since the last
    physics step, and subtract it from ``efc_aref`` (between ``mj_step1`` and
    ``mj_step2``). This covers the moving contact point, the rotating contact
    frame and both bodies' motion in one matrix product, with no per-contact
    Python loop. A contact set that changed since the last step (a contact
    made or lost) is skipped for that step.
    """

    def __init__(self, m: mujoco.MjModel, rolling_bodies: set[int]) -> None:
        body_mask = np.zeros(m.nbody, dtype=bool)
        body_mask[list(rolling_bodies)] = True
        self.mask = body_mask[m.geom_bodyid]  # per geom: on a rolling body
        self.sparse = bool(mujoco.mj_isSparse(m))
        self.reset()

    def reset(self) -> None:
        self._layout: tuple[bytes, bytes] | None = None
        self._rows = np.zeros(0, dtype=int)
        self._key: bytes | None = None
        self._J: np.ndarray | None = None

    def rows(self, c: Contacts) -> tuple[np.ndarray, np.ndarray]:
        """(efc rows of the rolling contacts' tangential directions, their contact geoms)."""
        sel = (self.mask[c.geom[:, 0]] | self.mask[c.geom[:, 1]]) & c.ok
        a = c.adr[sel]
        return np.column_stack((a + 1, a + 2)).ravel(), c.geom[sel]

    def jacobian_rows(self, m: mujoco.MjModel, d: mujoco.MjData, rows: np.ndarray) -> np.ndarray:
        if not self.sparse:
            return d.efc_J.reshape(d.nefc, m.nv)[rows]
        dense = np.zeros((d.nefc, m.nv))
        mujoco.mju_sparse2dense(dense, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind)
        return dense[rows]

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData, c: Contacts | None = None) -> None:
        c = Contacts.of(d) if c is None else c
        layout = (c.geom.tobytes(), c.adr.tobytes())
        if layout != self._layout:  # contacts made or lost, or the efc rows moved
            rows, geoms = self.rows(c)
            self._layout, self._rows = layout, rows
            key = geoms.tobytes()
            if key != self._key:  # another contact set: no previous Jacobian to difference
                self._key, self._J = key, None
        rows = self._rows
        J = self.jacobian_rows(m, d, rows)
        if self._J is not None:
            d.efc_aref[rows] -= (J - self._J) @ d.qvel * (1.0 / m.opt.timestep)
        self._J = J
