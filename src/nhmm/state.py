"""Layout of the robot's configuration and auxiliary velocities.

Configuration ``q`` (shape (8,)): platform (x [m], y [m], θ [rad]) then arm
(θ1, θ2, θ3 [rad], φ [rad], ρ [rad]). φ is the orientation of the output wheel
after joint 2 (paper eq. 8); ρ the angle of gear 1's input wheel, ρ̇ = η2.

Auxiliary velocities ``zeta`` (shape (4,)): ζ = (v [m/s], ω [rad/s], η1, η2 [rad/s]).
"""

from __future__ import annotations

from enum import IntEnum


class Q(IntEnum):
    """Index of each coordinate in the configuration vector ``q``."""

    X = 0
    Y = 1
    THETA = 2
    THETA1 = 3
    THETA2 = 4
    THETA3 = 5
    PHI = 6
    RHO = 7


class Z(IntEnum):
    """Index of each auxiliary velocity in ``zeta``."""

    V = 0
    OMEGA = 1
    ETA1 = 2
    ETA2 = 3


NQ = len(Q)
NZETA = len(Z)
PLATFORM_Q = slice(Q.X, Q.THETA + 1)
ARM_Q = slice(Q.THETA1, Q.PHI + 1)
PLATFORM_ZETA = slice(Z.V, Z.OMEGA + 1)
ARM_ZETA = slice(Z.ETA1, Z.ETA2 + 1)
Q_NAMES = [c.name.lower() for c in Q]
"""Names of the coordinates of ``q``: x, y, theta, theta1, theta2, theta3, phi, rho."""
ZETA_NAMES = [c.name.lower() for c in Z]
"""Names of the auxiliary velocities: v, omega, eta1, eta2."""
