"""The compiled laws' numbers: what ``PartController.compiled()`` returns first.

0–2 are the laws of :mod:`nhmm.control.kernels` (hold, circle tracking, the NCS plan);
from :data:`FIRST` the chained laws of :mod:`nhmm.control.law_kernels`. A module of its
own, without imports, so that a law can name its number without importing the kernels.
"""

HOLD, CIRCLE, NCS_ARM = 0, 1, 2
ASTOLFI = 10
ASTOLFI_RESTARTS = 11
ZHANG_HIRSCHORN = 12
SAMSON = 13
HOMOGENEOUS = 14
POMET = 15
SINUSOIDAL = 16
SAMPLED_STEERING = 17
NCS_CORRECTING = 18
ASTOLFI_CORRECTING = 19
NCS_ITERATIVE = 20
FIRST = ASTOLFI
"""The first number of :mod:`nhmm.control.law_kernels`'s table."""

SAME, CHANGED, PLAN = 0, 1, 2
"""What a law's re-planning check returns (:func:`nhmm.control.law_kernels.part_at_step`):
ζr as before; changed; a plan is due that the law makes in Python."""
