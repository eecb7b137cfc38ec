"""The mujoco plant's native path: whole control steps and runs in one compiled call.

Numba kernels call MuJoCo's C functions (``mj_step1``, ``mj_step2``, ``mj_fullM``) by
address and read ``mjData`` through its raw address, without the GIL, over a table of
robots:

- :mod:`.capi`: MuJoCo's function addresses and mjData's layout, by the C compiler from
  the wheel's headers, checked against the bindings (None without a C compiler);
- :mod:`.layout`: the slots of the kernels' tables;
- :mod:`.memory`: addresses turned into arrays, functions called by address;
- :mod:`.kernels`: one robot's control step (the per-step path's calls, in its order);
- :mod:`.loop`: whole runs with their logged instants (the module the path loads);
- :mod:`.steps`: :class:`~nhmm.plants.mujoco.native.steps.NativeSteps`, the table of
  robots and the calls on it;
- :mod:`.group`: :class:`~nhmm.plants.mujoco.native.group.NativeGroup`, robots run on
  together with their logged rows, and ``run_natively`` (a mujoco plant's
  :meth:`~nhmm.plants.base.Plant.run_steps` on this path).

Its trajectories are bit-identical to the per-step compiled path (``tests/test_compiled.py``).
"""
