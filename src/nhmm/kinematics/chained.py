r"""Chained form with two inputs and the target shift that keeps it.

The n-state chained system (paper eq. 10, 17) is

.. math:: \dot x_1 = w_1,\quad \dot x_2 = w_2,\quad \dot x_i = x_{i-1} w_1\ (i = 3..n).

To stabilize at a point :math:`z^*` other than the origin we use

.. math:: x_1 = z_1 - z_1^*,\qquad
          x_i = z_i - \sum_{j=2}^{i} z_j^* \frac{x_1^{\,i-j}}{(i-j)!}\quad (i \ge 2),

which is the chart :math:`z \mapsto z^*` composed with the flow of
:math:`g_1` (the drift field of :math:`w_1`). One checks
:math:`\dot x_i = x_{i-1} w_1` directly, so ``x`` is again in chained form
with the same inputs, and ``x = 0`` exactly when ``z = z*``.
"""

from __future__ import annotations

from math import factorial

from nhmm.kinematics.chart import Vec


def chained_rhs(x: Vec, w: Vec) -> list[float]:
    """Right-hand side of the chained system.

    Args:
        x: Chained state, length n >= 2.
        w: Chained inputs (w1, w2).

    Returns:
        ẋ, length n.
    """
    w1, w2 = w
    xdot = [w1, w2]
    for i in range(2, len(x)):
        xdot.append(x[i - 1] * w1)
    return xdot


def shift_to_target(z: Vec, z_target: Vec) -> list[float]:
    """Chained coordinates ``z`` relative to the target ``z_target`` (see module doc)."""
    x1 = z[0] - z_target[0]
    x = [x1]
    for i in range(1, len(z)):
        acc = z[i]
        for j in range(1, i + 1):
            acc -= z_target[j] * x1 ** (i - j) / factorial(i - j)
        x.append(acc)
    return x


def unshift_from_target(x: Vec, z_target: Vec) -> list[float]:
    """Inverse of :func:`shift_to_target`."""
    x1 = x[0]
    z = [x1 + z_target[0]]
    for i in range(1, len(x)):
        acc = x[i]
        for j in range(1, i + 1):
            acc += z_target[j] * x1 ** (i - j) / factorial(i - j)
        z.append(acc)
    return z
