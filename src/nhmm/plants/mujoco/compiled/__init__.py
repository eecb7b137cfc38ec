"""The mujoco plant's compiled path: per-step numba kernels over MuJoCo's arrays.

- :mod:`.step_kernels`: :class:`~nhmm.plants.mujoco.compiled.step_kernels.StepKernels`,
  one plant's workspace and its per-step kernels (the physics step, the exact
  linearization's torque, a whole control step when both laws compile);
- :mod:`.state`: the model's indices packed for the kernels, and the configuration
  whose reads of q and ζ are one kernel call;
- :mod:`.slip`: the slip meter's compiled twin;
- :mod:`.kernels`: the kernel module :func:`nhmm.compiled.load` loads (configuration,
  admissible velocities, the control step), re-exporting the two below;
- :mod:`.contact_kernels`: the J̇q̇ compensation and the slip measurement;
- :mod:`.dynamic_kernels`: the starred terms and the exact-linearization torque.

Each kernel is the numba twin of a reference (NumPy) module, tested against it.
"""
