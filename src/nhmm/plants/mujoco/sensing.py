"""What the controllers see of the mujoco plant, and when their command arrives.

Encoders: the arm's angle readings (θ1, θ2, θ3, φ, ρ) get Gaussian noise of
standard deviation ``noise`` [rad] and are then quantized to ``step`` [rad] (a
reading is ``step · round(θ/step)``), one fresh draw per control step (the same
reading for every use within a step). The platform's pose is not an encoder
reading and stays exact. The draws come from ``numpy.random.default_rng(seed)``,
so a run is reproducible.

Delay: the command computed at control step k (torques, or the servo's rate
references) is applied at step k + ``delay``; before the first command arrives
the motors get zero.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from nhmm.state import Q

ENCODERS = (Q.THETA1, Q.THETA2, Q.THETA3, Q.PHI, Q.RHO)
"""The coordinates of q read by encoders (the arm's)."""


@dataclass
class Sensing:
    """Encoder noise and quantization, and a delay of the command (module doc).

    Args:
        noise: Standard deviation of the encoder noise [rad], ≥ 0.
        step: Encoder quantization step [rad], ≥ 0 (0: none).
        delay: Control steps between a command's computation and its application, ≥ 0.
        seed: Seed of the noise.
    """

    noise: float = 0.0
    step: float = 0.0
    delay: int = 0
    seed: int = 0
    _rng: np.random.Generator = field(init=False, repr=False)
    _at: float | None = field(init=False, default=None, repr=False)
    _offset: np.ndarray = field(init=False, repr=False)
    _pending: deque[np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.reset()

    @property
    def exact(self) -> bool:
        """No noise and no quantization: the encoders read the state as it is."""
        return self.noise == 0.0 and self.step == 0.0

    def reset(self) -> None:
        """Start afresh: the noise's generator from its seed, no reading drawn yet."""
        self._rng = np.random.default_rng(self.seed)
        self._at = None
        self._offset = np.zeros(len(ENCODERS))
        self._pending = deque()

    def read(self, t: float, q: np.ndarray, has_arm: bool) -> np.ndarray:
        """The encoders' reading of q at time t (one draw per distinct t)."""
        if self.exact or not has_arm:
            return q
        if t != self._at:
            self._at = t
            n = len(ENCODERS)
            self._offset = self._rng.normal(0.0, self.noise, n) if self.noise else np.zeros(n)
        out = q.copy()
        idx = list(ENCODERS)
        out[idx] = q[idx] + self._offset
        if self.step:
            out[idx] = self.step * np.round(out[idx] / self.step)
        return out

    def command(self, u: np.ndarray) -> np.ndarray:
        """The command to apply now, given the one just computed (zero until one arrives)."""
        if not self.delay:
            return u
        self._pending.append(np.array(u, dtype=float))
        if len(self._pending) > self.delay:
            return self._pending.popleft()
        return np.zeros_like(u, dtype=float)
