"""Kinematics of the (nh, nh) mobile manipulator: platform, arm, chained forms."""

from nhmm.kinematics.chained import chained_rhs, shift_to_target, unshift_from_target
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart

__all__ = [
    "ArmChart",
    "GearRatios",
    "PlatformChart",
    "chained_rhs",
    "shift_to_target",
    "unshift_from_target",
]
