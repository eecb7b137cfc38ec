"""The ``mujoco`` plant, one job per module (after dm_control's engine / index / math split).

- :mod:`.settings`: the plant's settings and limits (no MuJoCo import: the scenario
  validator reads them);
- :mod:`.index`: named indices into the compiled model (never magic integers);
- :mod:`.configuration`: the paper's (q, ζ) in and out of MuJoCo's qpos / qvel;
- :mod:`.admissible`: the admissible velocity basis G(q) and Ġζ over all dofs;
- :mod:`.rolling`: the J̇q̇ term MuJoCo omits in rolling-contact rows;
- :mod:`.slip`: slip, friction-cone use, train deflection, constraint residual;
- :mod:`.servo`: the PI velocity servo on the four motors;
- :mod:`.divergence`: MuJoCo's diverged-state warnings as an error;
- :mod:`.plant`: :class:`~nhmm.plants.mujoco.plant.MujocoPlant`, the stepping loop.

Import what you need from its module (``from nhmm.plants.mujoco.plant import
MujocoPlant``); this file imports nothing, so that the settings stay light.
"""
