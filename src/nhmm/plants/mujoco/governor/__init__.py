"""The mujoco plant's side of the governor (:mod:`nhmm.control.governor`).

- :mod:`.traction`: the limits of one control step as functions of the governor's λ̇
  (motor torques, and friction at each contact by exact contact solves);
- :mod:`.governing`: :class:`~nhmm.plants.mujoco.governor.governing.Governing`, the λ̇
  of each control step inside those limits, and the start λ(0);
- :mod:`.cruising`: which governed runs cruise in compiled code (λ = 1, λ̇ = 0: the native
  loop and the per-step compiled path), handing each other step to :mod:`.governing`.
"""
