"""Import the Rerun SDK for a recording without pandas: 39 MiB a recording never uses.

Rerun's Python SDK builds its columns with pyarrow. The first time pyarrow converts a
Python sequence (``pa.array([...])``, which Rerun does for most components, the
blueprint's among them) it asks whether the sequence is a pandas object, and to know
that it imports pandas if pandas is installed: 39 MiB of resident memory (pandas with
``pyarrow.compute``; docs/performance.md, "Memory of a recorded 10 s run"), for a
question whose answer is no: nhmm hands Rerun NumPy arrays and lists.

:func:`import_rerun` has pyarrow ask that question once while pandas cannot be imported
from this thread: pyarrow then keeps "no pandas" for its cheap check, and Python lists
and NumPy arrays convert exactly as before. :func:`restore_pandas_check` (the
recorder's close) puts pyarrow's pandas detection back to its first, lazy state, so that
after the recording a pandas object handed to pyarrow is seen as one again. Where pandas
is already imported, or pyarrow lacks that detection object, nothing is changed.
"""

from __future__ import annotations

import importlib.abc
import os
import sys
import threading
from types import ModuleType
from typing import Any


class _NoPandasHere(importlib.abc.MetaPathFinder):
    """Refuses to find pandas for the thread that installed it, and only for that thread."""

    def __init__(self) -> None:
        self.thread = threading.get_ident()

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> None:
        """Raise ModuleNotFoundError for pandas (and its submodules) on the owning thread."""
        if threading.get_ident() == self.thread and name.split(".")[0] == "pandas":
            raise ModuleNotFoundError(f"nhmm: {name} is not loaded for a recording", name=name)


def _pandas_shim() -> Any:
    """The lazy pandas detection of pyarrow (``pyarrow.lib._pandas_api``), or None."""
    lib = sys.modules.get("pyarrow.lib")
    shim = getattr(lib, "_pandas_api", None)
    return shim if callable(getattr(shim, "__init__", None)) else None


def import_rerun() -> ModuleType:
    """The ``rerun`` module, imported with telemetry off and pyarrow's pandas check made
    without importing pandas (module doc).
    """
    os.environ.setdefault("RERUN_TELEMETRY_ENABLED", "false")
    import pyarrow
    import rerun

    global _kept_out
    if "pandas" not in sys.modules and _pandas_shim() is not None:
        finder = _NoPandasHere()
        sys.meta_path.insert(0, finder)
        try:
            pyarrow.array([0])  # the first conversion of a sequence: pyarrow's pandas check
        finally:
            sys.meta_path.remove(finder)
        _kept_out = "pandas" not in sys.modules
    return rerun


def restore_pandas_check() -> None:
    """Put pyarrow's pandas detection back to its lazy first state, if pandas was kept out
    (pandas imported meanwhile, or not: it is looked for again at pyarrow's next need).
    """
    global _kept_out
    shim = _pandas_shim()
    if _kept_out and shim is not None:
        shim.__init__()
    _kept_out = False


_kept_out = False
"""Whether :func:`import_rerun` kept pandas out of pyarrow's check (then to restore)."""
