"""MuJoCo's C API for compiled code: the library's functions and the structs' layout.

The native path (:mod:`.steps`) steps robots from numba kernels that call ``mj_step1``,
``mj_step2`` and ``mj_fullM`` themselves, reading ``mjData`` through its raw address
(``MjData._address``). What those kernels need is found here once per process:

- the functions' addresses in the ``libmujoco`` that the ``mujoco`` package loaded;
- the byte offsets of the ``mjData`` and ``mjContact`` fields they read, by the C
  compiler from the headers that ship in the ``mujoco`` wheel (``offsetof`` in a small
  program built with ``cc``; cached under ``~/.cache/nhmm``, keyed by the headers);
- a check of every offset against the Python bindings' own views of a live ``MjData``
  (the pointers and the counts must agree), so a wrong layout cannot be used.

:func:`layout` returns None, with the reason in :data:`WHY_NOT`, where any of it fails
(no C compiler, another MuJoCo): the plant then keeps its per-step compiled path.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from nhmm.plants.mujoco.native.layout import CONTACT_FIELDS, DATA_FIELDS, FUNCTIONS

WHY_NOT: list[str] = []
"""Why the native path is unavailable (empty while it is, or before :func:`layout`)."""

_PROGRAM = """
#include <stddef.h>
#include <stdio.h>
#include <mujoco/mujoco.h>
int main(void) {{
  printf("{{");
  {fields}
  printf("\\"mjContact\\": %zu, \\"mjWarningStat\\": %zu, \\"number\\": %zu}}\\n",
         sizeof(mjContact), sizeof(mjWarningStat), offsetof(mjWarningStat, number));
  return 0;
}}
"""


@dataclass(frozen=True)
class Layout:
    """Offsets [bytes] of the fields the native kernels read, and the functions' addresses."""

    data: dict[str, int]
    contact: dict[str, int]
    contact_size: int
    warning_size: int
    warning_number: int
    functions: dict[str, int]


_CACHE: list[Layout | None] = []


def _include() -> Path:
    return Path(mujoco.__file__).parent / "include"


def _compile_offsets() -> dict[str, int]:
    """The offsets, from the C compiler and the wheel's headers (cached on disk)."""
    inc = _include()
    headers = sorted((inc / "mujoco").glob("*.h"))
    key = hashlib.sha256(b"".join(h.read_bytes() for h in headers)).hexdigest()[:16]
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "nhmm"
    cached = cache / f"mujoco-layout-{mujoco.__version__}-{key}.json"
    if cached.is_file():
        return dict(json.loads(cached.read_text()))
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        raise OSError("no C compiler (cc or gcc) to read mjData's layout with")
    lines = [f'printf("\\"mjData.{f}\\": %zu, ", offsetof(mjData, {f}));' for f in DATA_FIELDS] + [
        f'printf("\\"mjContact.{f}\\": %zu, ", offsetof(mjContact, {f}));' for f in CONTACT_FIELDS
    ]
    with tempfile.TemporaryDirectory() as tmp:
        src, exe = Path(tmp) / "layout.c", Path(tmp) / "layout"
        src.write_text(_PROGRAM.format(fields="\n  ".join(lines)))
        subprocess.run(
            [cc, "-I", str(inc), str(src), "-o", str(exe)], check=True, capture_output=True
        )
        out = json.loads(subprocess.run([str(exe)], check=True, capture_output=True).stdout)
    cache.mkdir(parents=True, exist_ok=True)
    tmp_file = cached.with_suffix(f".{os.getpid()}.tmp")
    tmp_file.write_text(json.dumps(out))
    os.replace(tmp_file, cached)  # atomic: parallel workers never read half a file
    return dict(out)


def _function_addresses() -> dict[str, int]:
    path = next(Path(mujoco.__file__).parent.glob("libmujoco.so*"), None)
    if path is None:
        raise OSError("libmujoco.so not found beside the mujoco package")
    lib = ctypes.CDLL(str(path))
    return {f: int(ctypes.cast(getattr(lib, f), ctypes.c_void_p).value or 0) for f in FUNCTIONS}


def _u64(addr: int) -> int:
    return int(ctypes.c_uint64.from_address(addr).value)


def _i32(addr: int) -> int:
    return int(ctypes.c_int32.from_address(addr).value)


def _check(lay: Layout) -> None:
    """Every offset against the bindings' views of a live MjData with contacts."""
    m = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><geom type='plane' size='1 1 .1'/><body pos='0 0 .05'>"
        "<freejoint/><geom size='.1'/></body></worldbody></mujoco>"
    )
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    base = d._address
    o = lay.data
    for name in ("qpos", "qvel", "xmat", "qfrc_bias", "qfrc_passive", "efc_J", "efc_aref"):
        view = getattr(d, name)
        if view.size and _u64(base + o[name]) != view.ctypes.data:
            raise ValueError(f"mjData.{name}: offset {o[name]} does not hold its pointer")
    for name in ("ncon", "nefc", "ne"):
        if _i32(base + o[name]) != getattr(d, name):
            raise ValueError(f"mjData.{name}: offset {o[name]} does not hold its count")
    if d.ncon < 1:
        raise ValueError("the layout check found no contact to read")
    contact = _u64(base + o["contact"])
    if contact != d.contact.efc_address.ctypes.data - lay.contact["efc_address"]:
        raise ValueError("mjData.contact / mjContact.efc_address: offsets disagree")
    if _i32(contact + lay.contact["dim"]) != int(d.contact.dim[0]):
        raise ValueError("mjContact.dim: offset does not hold the contact's dimension")
    if ctypes.c_double.from_address(base + o["time"]).value != d.time:
        raise ValueError("mjData.time: offset does not hold the time")


def layout() -> Layout | None:
    """The checked layout and function addresses, or None (:data:`WHY_NOT` says why)."""
    if not _CACHE:
        try:
            off = _compile_offsets()
            lay = Layout(
                data={f: off[f"mjData.{f}"] for f in DATA_FIELDS},
                contact={f: off[f"mjContact.{f}"] for f in CONTACT_FIELDS},
                contact_size=off["mjContact"],
                warning_size=off["mjWarningStat"],
                warning_number=off["number"],
                functions=_function_addresses(),
            )
            _check(lay)
            _CACHE.append(lay)
        except (OSError, ValueError, KeyError, subprocess.CalledProcessError) as err:
            WHY_NOT.append(f"{type(err).__name__}: {err}")
            _CACHE.append(None)
    return _CACHE[0]


def offsets_array(lay: Layout) -> np.ndarray:
    """The layout as the record the native kernels read (:data:`.layout.LAYOUT`, shape (1,))."""
    from nhmm.plants.mujoco.native.layout import LAYOUT

    out = np.zeros(1, dtype=LAYOUT)
    o = out[0]
    for f in DATA_FIELDS:
        o[f] = lay.data[f]
    for f in CONTACT_FIELDS:
        o["c_" + f] = lay.contact[f]
    o["c_size"], o["w_size"], o["w_number"] = lay.contact_size, lay.warning_size, lay.warning_number
    for f in FUNCTIONS:
        o[f] = lay.functions[f]
    return out
