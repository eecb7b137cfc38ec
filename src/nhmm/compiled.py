"""The compiled path's switch: numba kernel modules, loaded once, or the reference path.

Two kernel modules exist: :mod:`nhmm.plants.mujoco.compiled.kernels` (the mujoco plant's per-step
arithmetic) and :mod:`nhmm.control.kernels` (the kinematic laws that can be compiled).
Each has a reference, the NumPy / plain-Python code it repeats, which every path keeps
and ``tests/test_compiled.py`` compares it to.

A law's arithmetic is written once (:func:`jitable`): plain Python functions that the
reference path calls as they are and the kernel modules compile into their own code
(``numba.extending.register_jitable``), so both paths run the same lines.

Where numba is missing or cannot compile here, nhmm says so once (a ``RuntimeWarning``)
and runs the reference path. ``NHMM_COMPILED=0`` in the environment chooses the reference
path everywhere; ``MujocoPlant(compiled=False)`` for one plant.
"""

from __future__ import annotations

import importlib
import os
import warnings
from collections.abc import Callable
from types import ModuleType
from typing import Any, TypeVar

_LOADED: dict[str, ModuleType | None] = {}
_JITABLE: list[Callable[..., Any]] = []

F = TypeVar("F", bound=Callable[..., Any])


def jitable(fn: F) -> F:
    """Mark ``fn`` as arithmetic both paths run: a plain function on the reference path, and
    compiled into the kernels that call it (:func:`register_jitables`). It must keep to
    what numba compiles: scalars, float arrays, ``math``, loops; no Python objects.
    """
    _JITABLE.append(fn)
    return fn


def register_jitables() -> None:
    """Make every :func:`jitable` function so far callable from numba kernels (a kernel
    module calls this after importing the law modules, before its kernels compile).
    """
    from numba.extending import register_jitable

    for fn in _JITABLE:
        if not getattr(fn, "_nhmm_registered", False):
            register_jitable(fn)
            fn._nhmm_registered = True  # type: ignore[attr-defined]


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
