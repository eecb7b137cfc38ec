r"""What the governor may ask of the motors and the contacts in one control step.

At the start of a control step (after ``mj_step1`` and the J̇q̇ compensation) the state is
fixed and the only choice left is the motor torque τ. The exact linearization's torque is
affine in the governor's rate λ̇ (:mod:`nhmm.control.governor`): τ(λ̇) = τ₀ + λ̇ τ₁. The
contact forces it gives are solved exactly on a scratch copy of the data
(``mj_fwdActuation``, ``mj_fwdAcceleration``, ``mj_fwdConstraint``: the calls
``mj_step2`` makes, noslip included). They are *not* affine in τ: the elliptic cones
couple the normal forces to the friction they carry, and the wheel torque's reaction
pitches the sprung chassis and moves load between the wheels and the caster (on one
measured step f_n was 32 N where an affine extrapolation from a 1 % probe said 46 N).
So between solves the forces are taken on the chord from λ̇ = 0 to the last solved λ̇
(:meth:`TractionLimits.chord`), exact at both ends, and the governor decides on exact
solves (:mod:`.governing`).

:meth:`TractionLimits.excess` is the largest of, over every motor, wheel–floor contact
and ball–gear contact,

.. math:: \frac{|\tau_i|}{m_\tau\,\bar\tau_i} - 1,\qquad
          \frac{\|f_t\| - m_f\,\mu f_n}{\mu\,\bar f_n},

with the torque margin m_τ, the friction margin m_f and f̄_n the contact's normal force
at τ₀ (a scale that keeps the second term dimensionless): ≤ 0 when every limit holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from nhmm.plants.mujoco.compiled.slip import CompiledSlipMeter
from nhmm.plants.mujoco.governor.search import chord_slope, line_excess
from nhmm.plants.mujoco.rolling import Contacts
from nhmm.plants.mujoco.slip import SlipMeter


@dataclass(frozen=True)
class Margins:
    """The governor's margins: |τ_i| ≤ ``torque`` × range, ‖f_t‖ ≤ ``friction`` × μ f_n;
    λ grows only while holding it (λ̇ = 0) keeps ``cruise`` × those margins.
    """

    torque: float = 0.95
    friction: float = 0.8
    cruise: float = 0.6


class TractionLimits:
    """The limits of one control step as a function of λ̇ (module doc).

    Args:
        m: The model.
        actuators: The motors, in the order of the torques.
        meter: The plant's slip meter (it knows the wheel and gear contact rows).
        margins: The governor's margins.
    """

    def __init__(
        self,
        m: mujoco.MjModel,
        actuators: list[int],
        meter: SlipMeter | CompiledSlipMeter,
        margins: Margins,
    ) -> None:
        self.m = m
        self.actuators = actuators
        self.meter = meter
        self.margins = margins
        self.scratch = mujoco.MjData(m)
        self.range = np.abs(m.actuator_ctrlrange[actuators]).min(axis=1)
        self.elliptic = m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._d: mujoco.MjData | None = None
        self._active = False
        self._sel = np.zeros(0, dtype=int)
        self._mu = np.zeros(0)
        self._tau = (np.zeros(0), np.zeros(0))
        self._f0 = np.zeros((0, 3))
        self._slope = np.zeros((0, 3))

    def _forces(self, tau: np.ndarray) -> np.ndarray:
        """The contacts' rows (k, 3) of efc_force under τ, solved on the scratch copy."""
        m, s = self.m, self.scratch
        assert self._d is not None
        mujoco.mj_copyData(s, m, self._d)
        s.ctrl[self.actuators] = tau
        mujoco.mj_fwdActuation(m, s)
        mujoco.mj_fwdAcceleration(m, s)
        mujoco.mj_fwdConstraint(m, s)
        return s.efc_force[self._sel].copy()

    def begin(self, d: mujoco.MjData, c: Contacts, tau0: np.ndarray, tau1: np.ndarray) -> bool:
        """Start a control step's prediction along τ₀ + λ̇ τ₁: solve the forces at λ̇ = 0.
        False when the model has no wheel or gear contact now (or cones are not elliptic).
        """
        self._tau = (tau0, tau1)
        rows = self.meter.rows(d, c)
        self._active = bool(rows) and self.elliptic
        if not self._active:
            return False
        self._d = d
        self._sel = np.concatenate([r for _, _, r, _ in rows])
        self._mu = np.concatenate([mu for _, _, _, mu in rows])
        self._f0 = self._forces(tau0)
        self._slope = np.zeros_like(self._f0)
        return True

    @property
    def active(self) -> bool:
        """Whether this step's forces are predicted (wheel or gear contacts, elliptic cones)."""
        return self._active

    def chord(self, lam_dot: float) -> np.ndarray:
        """Solve the forces at ``lam_dot`` and take the chord from λ̇ = 0 to there as the
        forces' line (exact at both ends; the forces are not affine in τ: the normal forces
        of the elliptic cones couple to the friction they carry). Returns those forces.
        """
        tau0, tau1 = self._tau
        if not self._active:
            return np.zeros((0, 3))
        f = self._forces(tau0 + lam_dot * tau1)
        chord_slope(f, self._f0, lam_dot, self._slope)
        return f

    def forces_line(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f at λ̇ = 0, df/dλ̇ of the current chord, μ) of the contacts."""
        return self._f0, self._slope, self._mu

    def excess(self, scale: float = 1.0) -> Callable[[float], float]:
        """The function λ̇ ↦ largest scaled excess over the limits (module doc), with the
        margins × ``scale``, along the step's torque line and the current force chord.
        """
        tau0, tau1 = self._tau
        lim_t = scale * self.margins.torque * self.range
        mf = scale * self.margins.friction
        fa, fb, mu, active = self._f0, self._slope, self._mu, self._active
        norm = mu * np.maximum(np.abs(fa[:, 0]), 1e-9)

        def excess(lam_dot: float) -> float:
            return line_excess(tau0, tau1, lim_t, fa, fb, mu, norm, mf, active, lam_dot)

        return excess
