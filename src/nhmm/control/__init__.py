"""Kinematic controllers: they give reference velocities ζr (and ζ̇r)."""

from nhmm.control.astolfi import Astolfi, AstolfiLaw, lambda_matrix, place_poles
from nhmm.control.base import Hold, PartController, RobotController
from nhmm.control.ncs_polynomial import NCSPolynomial, steering_matrices
from nhmm.control.tracking import CircleTracking
from nhmm.control.zhang_hirschorn import ZhangHirschorn

__all__ = [
    "Astolfi",
    "AstolfiLaw",
    "CircleTracking",
    "Hold",
    "NCSPolynomial",
    "PartController",
    "RobotController",
    "ZhangHirschorn",
    "lambda_matrix",
    "place_poles",
    "steering_matrices",
]
