"""Load nhmm's cached kernels without numba's compiler registries: 26 MiB a run never uses.

Before numba loads a function from its cache (``numba.core.caching.Cache.load_overload``)
it refreshes the CPU target: ``refresh()`` imports every implementation numba can lower
(``numba.np.linalg``, ``arraymath``, ``npyimpl``, the typed containers, ...; arraymath's
BLAS check imports ``scipy.linalg``) and fills the typing and lowering registries. That is
what *compiling* needs. Loading needs only numba's runtime (NRT), which the loaded machine
code calls: the cache holds the code, linked, and the types it was compiled for.

:func:`install` makes a cache load of one of nhmm's functions initialise the runtime and
load, nothing else (docs/performance.md, "Memory of a recorded run (session 12)": the
mujoco run's kernels 199.7 -> 174.1 MiB loaded, a trivial cached function 64 -> 36 MiB
after ``import numba``; ``scipy.linalg`` not imported). A function the cache does not
hold is compiled exactly as before: numba's compiler refreshes the registries itself
before it compiles (``numba.core.compiler.CompilerBase``). Functions of other packages
load as numba loads them. The loaded code is the same machine code either way, so
results are bit for bit the same. A numba without the internals this relies on is left as it is.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

_INSTALLED: list[Callable[[str], bool]] = []


def ours(module: str) -> bool:
    """Whether a function defined in ``module`` is one of nhmm's (its kernels)."""
    return module == "nhmm" or module.startswith("nhmm.")


def install(owned: Callable[[str], bool] = ours) -> bool:
    """Make numba load the cached functions of modules ``owned(name)`` says are nhmm's
    without refreshing its registries (module doc); True if numba's cache is patched (now
    or before). Idempotent; imports numba (call it where kernels are about to load).
    """
    if _INSTALLED:
        return True
    try:
        from numba.core import caching
        from numba.core.runtime import rtsys
    except ImportError:  # no numba: the reference path, nothing to load
        return False
    cache = caching.Cache
    needed = ("load_overload", "_load_overload", "_guard_against_spurious_io_errors")
    if not all(hasattr(cache, n) for n in needed) or not hasattr(rtsys, "initialize"):
        return False  # another numba: its own loading, unchanged
    numba_load = cache.load_overload

    def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        py_func = getattr(self, "_py_func", None)
        if not owned(str(getattr(py_func, "__module__", ""))):
            return numba_load(self, sig, target_context)
        rtsys.initialize(target_context)  # what the loaded code calls (NRT)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload.__doc__ = numba_load.__doc__
    cache.load_overload = load_overload  # type: ignore[method-assign]
    _INSTALLED.append(owned)
    return True
