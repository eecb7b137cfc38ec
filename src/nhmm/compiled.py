"""The compiled path's switch: numba kernel modules, loaded once, or the reference path.

Two kernel modules exist: :mod:`nhmm.plants.mujoco.compiled.kernels` (the mujoco plant's per-step
arithmetic) and :mod:`nhmm.control.kernels` (the kinematic laws that can be compiled).
Each has a reference, the NumPy / plain-Python code it repeats, which every path keeps
and ``tests/test_compiled.py`` compares it to.

Where numba is missing or cannot compile here, nhmm says so once (a ``RuntimeWarning``)
and runs the reference path. ``NHMM_COMPILED=0`` in the environment chooses the reference
path everywhere; ``MujocoPlant(compiled=False)`` for one plant.
"""

from __future__ import annotations

import importlib
import os
import warnings
from types import ModuleType

_LOADED: dict[str, ModuleType | None] = {}


def wanted(choice: bool | None = None) -> bool:
    """Whether the compiled path is asked for: ``choice``, or (None) ``NHMM_COMPILED`` != 0."""
    if choice is not None:
        return choice
    return os.environ.get("NHMM_COMPILED", "1") != "0"


def load(name: str, choice: bool | None = None) -> ModuleType | None:
    """The kernel module ``name`` (compiled, or loaded from numba's cache), or None for the
    reference path (not wanted, or it cannot load: then a warning, once per process).
    """
    if not wanted(choice):
        return None
    if name not in _LOADED:
        try:
            module = importlib.import_module(name)
            module.warm()
            _LOADED[name] = module
        except Exception as err:  # numba missing, or an LLVM that cannot compile here
            if not any(m is None for m in _LOADED.values()):
                warnings.warn(
                    f"nhmm: the compiled path could not load ({type(err).__name__}: {err}); "
                    "running the reference (NumPy) path, about 2-3x slower on mujoco",
                    RuntimeWarning,
                    stacklevel=2,
                )
            _LOADED[name] = None
    return _LOADED[name]
