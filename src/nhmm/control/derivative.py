"""The rate of a law along the motion: d/dτ g(t + τ, y + τ ẏ) at τ = 0.

By complex step where the law allows it, else by 4th-order central differences; the
method, its error and when each is used are in :mod:`nhmm.control.protocol`'s doc.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from nhmm.errors import ControllerSetupError, NhmmWarning

H_COMPLEX = 1e-20
"""The complex step [in units of the direction] (module doc)."""
FD_REL = 1e-3
"""The central differences' step: each coordinate moves at most this fraction of its size."""
AGREE = 1e-6
"""Relative agreement of complex step and central differences asked at the first use."""


def two_numbers(v: Any, what: str) -> tuple[Any, Any]:
    """``v`` as a pair; ``what`` names the law in the error."""
    try:
        a, b = v
    except (TypeError, ValueError):
        raise ControllerSetupError(f"{what} must return two numbers, got {v!r}") from None
    return a, b


@dataclass
class Derivative:
    """d/dτ g(t + τ, y + τ ẏ) at τ = 0 of a law g, by complex step or central differences
    (module doc); the method is settled at the first call.
    """

    g: Callable[[Any, Any], Any]
    name: str
    time_invariant: bool = False
    method: str = ""
    """"complex" or "central" once settled."""

    def __call__(self, t: float, y: np.ndarray, ydot: np.ndarray) -> tuple[float, float]:
        """d(u1, u2)/dt at time t along the chained state y and its rate ``ydot``."""
        if self.time_invariant and not np.any(ydot):
            return 0.0, 0.0
        if self.method == "central":
            return self.central(t, y, ydot)[0]
        out = self.complex(t, y, ydot)
        if self.method == "":
            self.method = "complex" if self._agrees(out, t, y, ydot) else ""
        if self.method == "" or out is None:  # not complex-safe (or a branch first met now)
            self.method = "central"
            warnings.warn(
                f"nhmm: the law {self.name} is not complex-step safe (a real-only "
                "function such as math.cos, or abs): its rate is taken by central "
                "differences, accurate only where the law is smooth on the step; write "
                "it with NumPy's functions or give its analytic rate (du / dzeta)",
                NhmmWarning,
                stacklevel=4,
            )
            return self.central(t, y, ydot)[0]
        return out

    def _agrees(
        self, out: tuple[float, float] | None, t: float, y: np.ndarray, ydot: np.ndarray
    ) -> bool:
        """Whether the complex step ran and agrees with central differences within their
        own error (estimated from two steps) plus :data:`AGREE` relative: catches a law
        that drops the imaginary part silently (abs, a cast to float).
        """
        if out is None:
            return False
        ref, err = self.central(t, y, ydot)
        scale = max(1.0, *(abs(v) for v in ref))
        return max(abs(a - b) for a, b in zip(out, ref, strict=True)) <= 100 * err + AGREE * scale

    def complex(self, t: float, y: np.ndarray, ydot: np.ndarray) -> tuple[float, float] | None:
        """Im g(t + ih, y + ih ẏ) / h, or None if the law cannot take complex numbers."""
        h = H_COMPLEX
        tc = t if self.time_invariant else complex(t, h)
        yc = np.asarray(y, dtype=complex) + 1j * h * np.asarray(ydot, dtype=float)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", np.exceptions.ComplexWarning)
                a, b = two_numbers(self.g(tc, yc), self.name)
            return float(np.imag(a)) / h, float(np.imag(b)) / h
        except (TypeError, np.exceptions.ComplexWarning, ValueError, ArithmeticError):
            return None

    def central(
        self, t: float, y: np.ndarray, ydot: np.ndarray
    ) -> tuple[tuple[float, float], float]:
        """4th-order central differences and an estimate of their error (the step halved).

        The step τ moves each coordinate by at most :data:`FD_REL` of its own size (at
        least 1e-6 of the largest), and t by at most FD_REL s.
        """
        y = np.asarray(y, dtype=float)
        v = np.asarray(ydot, dtype=float)
        size = np.maximum(np.abs(y), 1e-6 * max(float(np.max(np.abs(y))), 1.0))
        moving = np.abs(v) > 0
        tau = FD_REL * (float(np.min(size[moving] / np.abs(v[moving]))) if moving.any() else 1.0)
        tau = min(tau, FD_REL)
        d1, d2 = self._stencil(t, y, v, tau), self._stencil(t, y, v, tau / 2)
        d = d2 + (d2 - d1) / 15  # Richardson: the O(τ⁴) terms cancel
        return (float(d[0]), float(d[1])), float(np.max(np.abs(d1 - d2)))

    def _stencil(self, t: float, y: np.ndarray, v: np.ndarray, tau: float) -> np.ndarray:
        dt = 0.0 if self.time_invariant else 1.0
        f = [np.array(two_numbers(self.g(t + k * tau * dt, y + k * tau * v), self.name), float)
             for k in (-2, -1, 1, 2)]  # fmt: skip
        return (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * tau)
