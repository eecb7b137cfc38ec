"""nhmm: doubly nonholonomic (nh, nh) mobile manipulators in MuJoCo.

A differential-drive platform (unicycle, class (2,0)) carrying a vertical
3-pendulum driven through Nakamura–Chung–Sørdalen ball-and-wheel gears.
"""

from nhmm.errors import ChartError, ControllerSetupError, NhmmError, NhmmWarning, ScenarioError

__version__ = "0.1.0"

__all__ = [
    "ChartError",
    "ControllerSetupError",
    "NhmmError",
    "NhmmWarning",
    "ScenarioError",
    "__version__",
]
