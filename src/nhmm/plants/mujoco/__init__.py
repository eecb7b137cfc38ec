"""The ``mujoco`` plant, by path: the physics pieces here, one sub-package per way to step.

The physics pieces, one job per module (after dm_control's engine / index / math split):

- :mod:`.settings`: the plant's settings and limits (no MuJoCo import: the scenario
  validator reads them);
- :mod:`.index`: named indices into the compiled model (never magic integers);
- :mod:`.configuration`: the paper's (q, ζ) in and out of MuJoCo's qpos / qvel;
- :mod:`.admissible`: the admissible velocity basis G(q) and Ġζ over all dofs;
- :mod:`.rolling`: the J̇q̇ term MuJoCo omits in rolling-contact rows;
- :mod:`.slip`: slip, friction-cone use, train deflection, constraint residual;
- :mod:`.servo`: the PI velocity servo on the four motors;
- :mod:`.sensing`: encoder noise and quantization, the command delay;
- :mod:`.divergence`: MuJoCo's diverged-state warnings and tipping over as an error;
- :mod:`.plant`: :class:`~nhmm.plants.mujoco.plant.MujocoPlant`, which picks a path
  and steps.

The paths of one physics step, each a sub-package:

- :mod:`.reference`: the NumPy step, the oracle the others are tested against;
- :mod:`.compiled`: per-step numba kernels over MuJoCo's arrays (the default);
- :mod:`.native`: whole control steps and runs in one compiled call through MuJoCo's
  C API (a compiled law, exact sensing, no governor);
- :mod:`.governor`: the plant's side of the governor (its limits and its λ̇).

Import what you need from its module (``from nhmm.plants.mujoco.plant import
MujocoPlant``); these ``__init__`` files import nothing, so that the settings stay light.
"""
