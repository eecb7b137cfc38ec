r"""The NCS 3-pendulum with the output-wheel angle φ (paper eqs. 4, 8, 9).

Arm configuration ``q = (θ1, θ2, θ3, φ)`` [rad]; inputs ``η = (η1, η2)``
[rad/s] with η1 = θ̇1 and η2 = ρ̇ (gear 1's input wheel):

.. math::
    \dot\theta_1 = \eta_1,\quad \dot\theta_2 = a_2 \sin\theta_1\,\eta_2,\quad
    \dot\theta_3 = a_3 \sin\theta_2\cos\theta_1\,\eta_2,\quad
    \dot\phi = \cos\theta_1\cos\theta_2\,\eta_2 .

Local chained form (valid for θ1, θ2 ∈ (−π/2, π/2)):

.. math::
    z_1 = \phi,\quad z_2 = a_2 a_3 \frac{\tan\theta_1}{\cos^3\theta_2},\quad
    z_3 = a_3\tan\theta_2,\quad z_4 = \theta_3,

    \nu_1 = \cos\theta_1\cos\theta_2\,\eta_2,\qquad
    \nu_2 = \dot z_2 = a_2 a_3\Big(\frac{\eta_1}{\cos^2\theta_1\cos^3\theta_2}
          + 3 a_2\frac{\sin^2\theta_1\sin\theta_2\,\eta_2}{\cos\theta_1\cos^4\theta_2}\Big).

ν2 is derived here as the time derivative of z2 along (8): ∂z2/∂θ1 · θ̇1 +
∂z2/∂θ2 · θ̇2 with θ̇2 = a2 sin θ1 η2. It agrees with the paper's printed
formula; ``tests/test_ncs_arm.py`` checks it by finite differences.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import atan, cos, pi, sin, tan

import numpy as np

from nhmm.errors import ChartError, ControllerSetupError
from nhmm.kinematics.chained import shift_to_target, unshift_from_target
from nhmm.kinematics.chart import Vec

HALF_PI = pi / 2


@dataclass(frozen=True)
class GearRatios:
    """Gear ratios of the NCS arm (paper eq. 4).

    Args:
        a2: Ratio from gear 1's sin-wheel to joint 2 [-], > 0.
        a3: Ratio from gear 2's sin-wheel to joint 3 [-], > 0.
    """

    a2: float
    a3: float

    def __post_init__(self) -> None:
        for name in ("a2", "a3"):
            value = getattr(self, name)
            if not (value > 0 and np.isfinite(value)):
                raise ControllerSetupError(f"gear ratio {name} = {value!r}: must be finite and > 0")


def G2(q: Vec, ratios: GearRatios) -> np.ndarray:
    """Admissible velocity basis of the arm with φ, shape (4, 2): (θ̇1, θ̇2, θ̇3, φ̇) = G2 η."""
    c1, s1, c2, s2 = cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1])
    return np.array([[1.0, 0.0], [0.0, ratios.a2 * s1], [0.0, ratios.a3 * s2 * c1], [0.0, c1 * c2]])


def check_in_chart(theta1: float, theta2: float) -> None:
    """Raise :class:`ChartError` unless θ1, θ2 ∈ (−π/2, π/2)."""
    for name, value in (("theta1", theta1), ("theta2", theta2)):
        if not (-HALF_PI < value < HALF_PI):
            raise ChartError(
                f"{name} = {value:.6g} rad ({np.degrees(value):.3f} deg) is outside the arm's "
                "chained-form chart: allowed is the open interval (-pi/2, pi/2)"
            )


def max_joint_error(q: Vec, target: Vec) -> float:
    """max_i |θ_i − θ_i*| over the three joints [rad] (q: (θ1, θ2, θ3, ...))."""
    return max(abs(float(q[i]) - float(target[i])) for i in range(3))


def chained_from_joint(q: Vec, ratios: GearRatios) -> list[float]:
    """Chained coordinates z = (z1..z4) of the arm configuration (θ1, θ2, θ3, φ), eq. 9."""
    check_in_chart(q[0], q[1])
    c2 = cos(q[1])
    a2a3 = ratios.a2 * ratios.a3
    return [q[3], a2a3 * tan(q[0]) / c2**3, ratios.a3 * tan(q[1]), q[2]]


def joint_from_chained(z: Vec, ratios: GearRatios) -> list[float]:
    """Inverse of :func:`chained_from_joint`; defined for every z ∈ R⁴."""
    theta2 = atan(z[2] / ratios.a3)
    theta1 = atan(z[1] * cos(theta2) ** 3 / (ratios.a2 * ratios.a3))
    return [theta1, theta2, z[3], z[0]]


def nu_from_eta(q: Vec, eta: Vec, ratios: GearRatios) -> tuple[float, float]:
    """Chained inputs ν of the arm inputs η at q (eq. 9 inputs)."""
    check_in_chart(q[0], q[1])
    c1, s1, c2, s2 = cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1])
    e1, e2 = eta
    a2, a3 = ratios.a2, ratios.a3
    nu1 = c1 * c2 * e2
    nu2 = a2 * a3 * (e1 / (c1**2 * c2**3) + 3 * a2 * s1**2 * s2 * e2 / (c1 * c2**4))
    return nu1, nu2


def eta_from_nu(q: Vec, nu: Vec, ratios: GearRatios) -> tuple[float, float]:
    """Arm inputs η that give the chained inputs ν at q (inverse of :func:`nu_from_eta`)."""
    check_in_chart(q[0], q[1])
    c1, s1, c2, s2 = cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1])
    a2, a3 = ratios.a2, ratios.a3
    e2 = nu[0] / (c1 * c2)
    e1 = c1**2 * c2**3 * nu[1] / (a2 * a3) - 3 * a2 * c1 * s1**2 * s2 * e2 / c2
    return e1, e2


def eta_from_nu_dot(
    q: Vec, qdot: Vec, nu: Vec, nudot: Vec, ratios: GearRatios
) -> tuple[float, float]:
    r"""Time derivative of :func:`eta_from_nu` along (q̇, ν̇).

    With η2 = ν1 / (c1 c2) and η1 = A ν2 − B η2, A = c1² c2³ / (a2 a3),
    B = 3 a2 c1 s1² s2 / c2:
    η̇2 = ν̇1 / (c1 c2) + η2 (tan θ1 θ̇1 + tan θ2 θ̇2), η̇1 = Ȧ ν2 + A ν̇2 − Ḃ η2 − B η̇2.
    """
    c1, s1, c2, s2 = cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1])
    a2, a3 = ratios.a2, ratios.a3
    t1d, t2d = qdot[0], qdot[1]
    e2 = nu[0] / (c1 * c2)
    e2d = nudot[0] / (c1 * c2) + e2 * (s1 / c1 * t1d + s2 / c2 * t2d)
    A = c1**2 * c2**3 / (a2 * a3)
    Ad = (-2 * c1 * s1 * c2**3 * t1d - 3 * c1**2 * c2**2 * s2 * t2d) / (a2 * a3)
    B = 3 * a2 * c1 * s1**2 * s2 / c2
    Bd = 3 * a2 * ((2 * s1 * c1**2 - s1**3) * s2 / c2 * t1d + c1 * s1**2 / c2**2 * t2d)
    e1d = Ad * nu[1] + A * nudot[1] - Bd * e2 - B * e2d
    return e1d, e2d


@dataclass(frozen=True)
class ArmChart:
    """Chained chart of the arm about a target (θ1*, θ2*, θ3*, φ*).

    Args:
        ratios: Gear ratios a2, a3.
        target: Target arm configuration (θ1, θ2, θ3, φ) [rad]; θ1, θ2 inside the chart.
    """

    ratios: GearRatios
    target: tuple[float, float, float, float]
    n: int = 4
    z_target: tuple[float, ...] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "z_target", tuple(chained_from_joint(self.target, self.ratios)))

    def to_chained(self, q: Vec) -> list[float]:
        """Chained state (4,) of joint configuration q = (θ1, θ2, θ3, φ), relative to the target."""
        return shift_to_target(chained_from_joint(q, self.ratios), self.z_target)

    def from_chained(self, x: Vec) -> list[float]:
        """Joint configuration (θ1, θ2, θ3, φ) of chained state x (relative to the target)."""
        return joint_from_chained(unshift_from_target(x, self.z_target), self.ratios)

    def qdot(self, q: Vec, zeta: Vec) -> list[float]:
        """q̇ of the arm's configuration along (η1, η2) = ``zeta``."""
        c1, s1, c2, s2 = cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1])
        e1, e2 = zeta
        return [e1, self.ratios.a2 * s1 * e2, self.ratios.a3 * s2 * c1 * e2, c1 * c2 * e2]

    def inputs_from_zeta(self, q: Vec, zeta: Vec) -> tuple[float, float]:
        """Chained inputs (u1, u2) of (η1, η2) at q."""
        return nu_from_eta(q, zeta, self.ratios)

    def zeta_from_inputs(self, q: Vec, w: Vec) -> tuple[float, float]:
        """(η1, η2) of chained inputs w = (u1, u2) at q."""
        return eta_from_nu(q, w, self.ratios)

    def zeta_from_inputs_dot(self, q: Vec, qdot: Vec, w: Vec, wdot: Vec) -> tuple[float, float]:
        """d(η1, η2)/dt of inputs w changing at ``wdot``, along q̇ = ``qdot``."""
        return eta_from_nu_dot(q, qdot, w, wdot, self.ratios)
