"""The compiled path's switch: numba kernel modules, loaded once, or the reference path.

Two kernel modules exist: :mod:`nhmm.plants.mujoco.compiled.kernels` (the mujoco plant's per-step
arithmetic) and :mod:`nhmm.control.kernels` (the kinematic laws that can be compiled).
Each has a reference, the NumPy / plain-Python code it repeats, which every path keeps
and ``tests/test_compiled.py`` compares it to.

A law's arithmetic is written once (:func:`jitable`): plain Python functions that the
reference path calls as they are and the kernel modules compile into their own code
(``numba.extending.register_jitable``), so both paths run the same lines.

numba checks a cached kernel against its own file only, not the files of the functions
it compiled in: a law edited in its module would leave the kernels that call it stale.
So this module keeps a stamp of the package's sources beside numba's cache and, when it
changes, drops the cache before any kernel loads (:func:`fresh_cache`).

Where numba is missing or cannot compile here, nhmm says so once (a ``RuntimeWarning``)
and runs the reference path. ``NHMM_COMPILED=0`` in the environment chooses the reference
path everywhere; ``MujocoPlant(compiled=False)`` for one plant.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import warnings
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any, TypeVar

_LOADED: dict[str, ModuleType | None] = {}
PACKAGE = Path(__file__).resolve().parent
"""The package's folder (its sources, and numba's cache beside them)."""
STAMP = "nhmm-numba-sources.sha256"
"""The file, in the cache's folder, with the digest of the sources it was made from."""


def sources_digest(root: Path = PACKAGE) -> str:
    """SHA-256 of every ``.py`` file under ``root`` (paths and contents, sorted)."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def cache_folders(root: Path = PACKAGE) -> list[Path]:
    """The folders numba keeps the package's cached kernels in: ``__pycache__`` beside each
    source folder, or under ``NUMBA_CACHE_DIR`` one folder per source folder, named as
    numba names it (the folder's name and the SHA-1 of its path).
    """
    dirs = sorted({f.parent for f in root.rglob("*.py")})
    custom = os.environ.get("NUMBA_CACHE_DIR")
    if not custom:
        return [d / "__pycache__" for d in dirs]
    name = [f"{d.name}_{hashlib.sha1(os.path.abspath(d).encode()).hexdigest()}" for d in dirs]
    return [Path(custom) / n for n in name]


def fresh_cache(root: Path = PACKAGE) -> bool:
    """Drop numba's cached kernels of the package if its sources changed since they were
    made (module doc); True if it dropped any. Only the package's own cache folders are
    touched (:func:`cache_folders`), also in a ``NUMBA_CACHE_DIR`` shared with others.
    """
    digest = sources_digest(root)
    custom = os.environ.get("NUMBA_CACHE_DIR")
    where = hashlib.sha1(str(root).encode()).hexdigest()[:16]
    stamp = Path(custom) / f"nhmm-{where}.sha256" if custom else root / "__pycache__" / STAMP
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return False
        stale = [f for d in cache_folders(root) for pat in ("*.nbi", "*.nbc") for f in d.glob(pat)]
        for f in stale:
            f.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest)
        return bool(stale)
    except OSError:  # a read-only install: numba keeps its cache elsewhere, by file times
        return False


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
    if not _LOADED:
        fresh_cache()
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
