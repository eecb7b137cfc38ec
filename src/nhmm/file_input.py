"""Reading nhmm's TOML files (scenarios, studies) and saying what is wrong in them.

:func:`read_toml` bounds the size, the encoding and the nesting, and reads only a
regular file (:func:`read_regular_file`: a FIFO would block the reader for ever, so a
path that names one, a socket, a device or a folder is refused before anything is read,
saying what it is); :func:`format_errors`
turns pydantic's errors into one line per problem that names the file, the dotted key,
the value and what is allowed; an unknown key gets the nearest allowed one ("did you
mean") and the keys its table takes. A table validated by a model chosen at run time
(a law's config, picked by ``kind``) reports its own errors through :class:`NestedErrors`.
"""

from __future__ import annotations

import difflib
import os
import stat
import tomllib
import types
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from nhmm.errors import ScenarioError

MAX_FILE_BYTES = 1_000_000
"""Largest scenario file read [bytes]."""
MAX_DEPTH = 6
"""Deepest nesting of tables and arrays a scenario may have (the deepest is 4:
``[mujoco.servo]`` keys, ``platform.controller.center`` items)."""


class NestedErrors(ValueError):
    """The errors of a table validated by a model chosen at run time (e.g. a law's config
    picked by ``kind``), raised by the validator that chose it; :func:`format_errors`
    reports them under the table's key.
    """

    def __init__(self, model: type[BaseModel], err: ValidationError, what: str) -> None:
        super().__init__(f"{what}: {err.error_count()} problem(s)")
        self.model, self.errors, self.what = model, err.errors(), what


class KeyedError(ValueError):
    """An error about one key below the field that raised it (``sub``: its name)."""

    def __init__(self, sub: str, value: Any, msg: str) -> None:
        super().__init__(msg)
        self.sub, self.value = sub, value


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models an annotation names (through Optional, Annotated, unions)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out: list[type[BaseModel]] = []
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _models_in(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        for a in typing.get_args(annotation):
            out += _models_in(a)
    return out


def model_at(model: type[BaseModel] | None, loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The model of the table at ``loc`` below ``model`` (None where it is not a model)."""
    for part in loc:
        if model is None or not isinstance(part, str) or part not in model.model_fields:
            return None
        found = _models_in(model.model_fields[part].annotation)
        model = found[0] if len(found) == 1 else None
    return model


def unknown_key_message(name: str, model: type[BaseModel] | None, where: str) -> str:
    """The message for an unknown key: the nearest allowed one and the keys ``where`` takes."""
    if model is None:
        return "unknown key"
    keys = list(model.model_fields)
    near = difflib.get_close_matches(name, keys, n=1, cutoff=0.6)
    hint = f"; did you mean '{near[0]}'?" if near else ""
    return f"unknown key{hint} {where} takes: {', '.join(keys)}"


def _lines(errors: list[Any], prefix: str, model: type[BaseModel] | None) -> list[str]:
    out = []
    for e in errors:
        key = prefix
        for part in e["loc"]:
            key += f"[{part}]" if isinstance(part, int) else ("." if key else "") + str(part)
        msg, value = e["msg"], e.get("input", None)
        shown = "(missing)" if e["type"] == "missing" else repr(value)
        cause = e.get("ctx", {}).get("error")
        if isinstance(cause, NestedErrors):
            out += _lines(cause.errors, key, cause.model)
            continue
        if isinstance(cause, KeyedError):
            key, shown, msg = f"{key}.{cause.sub}", repr(cause.value), str(cause)
        elif e["type"] == "extra_forbidden":
            loc = tuple(e["loc"])
            table = prefix + "".join(f".{p}" for p in loc[:-1] if isinstance(p, str))
            where = f"[{table.lstrip('.')}]" if table else "the top level"
            msg = unknown_key_message(str(loc[-1]), model_at(model, loc[:-1]), where)
        elif e["type"] == "literal_error" and "expected" in e.get("ctx", {}):
            msg = f"allowed: {e['ctx']['expected']}"
        out.append(f"  key '{key or '(top level)'}' = {shown}: {msg}")
    return out


def format_errors(
    source: str, err: ValidationError, model: type[BaseModel] | None = None, what: str = "scenario"
) -> str:
    """One line per problem of ``err`` (validating ``model``), under a line naming ``source``."""
    lines = _lines(err.errors(), "", model)
    return "\n".join([f"{source}: invalid {what} ({len(lines)} problem(s)):", *lines])


def depth(data: Any, limit: int = MAX_DEPTH + 1) -> int:
    """Nesting depth of dicts and lists, counted without recursion up to ``limit``."""
    level, deepest = [(data, 0)], 0
    while level:
        item, d = level.pop()
        deepest = max(deepest, d)
        if deepest >= limit:
            return deepest
        if isinstance(item, dict):
            level.extend((v, d + 1) for v in item.values())
        elif isinstance(item, list):
            level.extend((v, d + 1) for v in item)
    return deepest


_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


def kind_of(mode: int) -> str:
    """What a file of this ``st_mode`` is, in words ("a regular file", "a folder", ...)."""
    if stat.S_ISREG(mode):
        return "a regular file"
    return next((what for test, what in _KINDS if test(mode)), "not a regular file")


def not_regular(path: str | Path) -> str | None:
    """None if ``path`` is a regular file or does not exist; else what it is."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    return None if stat.S_ISREG(mode) else kind_of(mode)


def read_regular_file(path: str | Path, what: str, max_bytes: int) -> bytes:
    """The bytes of ``path``, refusing (:class:`ScenarioError`, naming the file) a path
    that does not exist, is not a regular file, cannot be read or is over ``max_bytes``.

    The file is opened without blocking and checked on the open descriptor, so a FIFO
    put in its place between a check and the read is refused too.
    """
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise ScenarioError(f"{p}: no such {what} file") from None
    except OSError as err:
        raise ScenarioError(f"{p}: cannot be read: {err.strerror or err}") from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise ScenarioError(f"{p}: is {kind_of(mode)}, not a {what} file (a regular file)")
    with os.fdopen(fd, "rb") as f:
        try:
            raw = f.read(max_bytes + 1)
        except OSError as err:
            raise ScenarioError(f"{p}: cannot be read: {err.strerror or err}") from None
    if len(raw) > max_bytes:
        size = os.stat(p).st_size if p.exists() else len(raw)
        raise ScenarioError(f"{p}: {size} bytes; a {what} file is at most {max_bytes} bytes")
    return raw


def read_toml(path: str | Path, what: str = "scenario") -> dict[str, Any]:
    """Read a TOML file of nhmm's (a scenario, a study): at most :data:`MAX_FILE_BYTES`,
    UTF-8, valid TOML; errors name the file. ``what`` names the kind in messages.
    """
    p = Path(path)
    raw = read_regular_file(p, what, MAX_FILE_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(
            f"{p}: not UTF-8 text (byte {err.start}: {raw[err.start : err.start + 1]!r}); "
            "TOML files are UTF-8"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{p}: not valid TOML: {err}") from None
    except RecursionError:
        raise ScenarioError(
            f"{p}: nested too deeply (arrays, tables or dotted keys); {what}s are at most "
            "a few levels deep"
        ) from None
