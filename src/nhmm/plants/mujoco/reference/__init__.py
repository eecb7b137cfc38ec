"""The mujoco plant's reference path: the physics step in NumPy, the test oracle.

- :mod:`.step`: :class:`~nhmm.plants.mujoco.reference.step.ReferenceStep` (one physics
  step: ``mj_step1``, the J̇q̇ compensation and the control, ``mj_step2``, the checks and
  the slip metrics) and ``reference_torque`` (the exact linearization's torque, governed
  or not, in NumPy).

The compiled and native paths repeat it and ``tests/test_compiled.py`` holds them to it.
"""
