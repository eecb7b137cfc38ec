"""The law registry: every kinematic law a scenario can name by ``kind``, built-in or not.

``@law("my_law", part="platform", config=MyLawConfig)`` registers a builder
``(cfg, setup) -> law`` (or a class: its ``from_config(cfg, setup)``, else ``cls(**keys)``).
The law it builds may be a :class:`~nhmm.control.base.PartController`, a
:class:`~nhmm.control.protocol.ChainedLaw`, a plain ``f(t, x) -> (u1, u2)`` in chained
coordinates or a :class:`~nhmm.control.protocol.QLaw` (docs/guide/own_law.md).

The built-ins register when their module is imported: :func:`load_builtins` imports every
module of :mod:`nhmm.control` (but the numba ``*kernels``), so a new built-in law is its
module alone. Other distributions add laws through the entry-point group ``nhmm.laws``:
each entry point names a module (or an object in one) whose import registers its laws,
loaded once, when a scenario names a kind not built in or when all laws are listed
(:func:`load_plugins`). A script may also register a law before it loads a scenario.
"""

from __future__ import annotations

import difflib
import importlib
import inspect
import pkgutil
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from typing import Any, Literal, TypeAlias

from pydantic import BaseModel, create_model

from nhmm.config_types import LawConfig
from nhmm.errors import NhmmError, NhmmWarning
from nhmm.kinematics.chart import ChainedChart
from nhmm.kinematics.ncs_arm import ArmChart, GearRatios
from nhmm.kinematics.unicycle import PlatformChart

Part: TypeAlias = Literal["platform", "arm", "both"]
PARTS = ("platform", "arm")
ENTRY_POINT_GROUP = "nhmm.laws"
"""The entry-point group other distributions add laws through."""
BUILTIN = "built-in"


class LawRegistrationError(NhmmError, ValueError):
    """A law cannot be registered (a kind taken, a config without ``kind``, a bad part)."""


@dataclass(frozen=True)
class PartSetup:
    """What a law's builder is given besides its config.

    Attributes:
        part: ``"platform"`` or ``"arm"``.
        start: The part's configuration at t = 0: platform (x [m], y [m], θ [rad]), arm
            (θ1, θ2, θ3, φ) [rad].
        target: The part's target, in the same coordinates.
        ratios: The controllers' gear ratios a2, a3 (``[robot]``).
        plant: The plant's name (``kinematic``, ``ideal``, ``mujoco``).
        sampled: Whether the plant samples the laws every ``control_dt`` (mujoco) rather
            than integrating the continuous closed loop.
        control_dt: The control step [s].
        Km: The exact linearization's gain [1/s].
    """

    part: Literal["platform", "arm"]
    start: tuple[float, ...]
    target: tuple[float, ...]
    ratios: GearRatios
    plant: str = "kinematic"
    sampled: bool = False
    control_dt: float = 1e-3
    Km: float = 200.0

    @property
    def chart(self) -> ChainedChart:
        """The part's chained chart about its target (platform eq. 20, arm eq. 9 shifted)."""
        if self.part == "platform":
            return PlatformChart(tuple(self.target))  # type: ignore[arg-type]
        return ArmChart(self.ratios, tuple(self.target))  # type: ignore[arg-type]


@dataclass(frozen=True)
class LawEntry:
    """A registered law.

    Attributes:
        kind: The name scenario files give in ``kind``.
        part: The part it drives: ``platform``, ``arm`` or ``both``.
        config: Its config model (a :class:`~nhmm.config_types.LawConfig`).
        build: ``build(cfg, setup)``: the law for one run.
        source: ``built-in``, the distribution and entry point, or the registering module.
        module: The module that registered it.
        summary: One line: the first line of the decorated object's docstring.
        time_reference: ζr follows a reference given in time (circle tracking), which a
            re-timing would change: the governor is off for it by default.
    """

    kind: str
    part: Part
    config: type[LawConfig]
    build: Callable[[Any, PartSetup], Any]
    source: str
    module: str
    summary: str
    time_reference: bool = False

    @property
    def parts(self) -> tuple[str, ...]:
        """The parts the law serves: ``("platform",)``, ``("arm",)`` or both."""
        return PARTS if self.part == "both" else (self.part,)

    def keys(self) -> list[str]:
        """Its config's keys but ``kind``, in order."""
        return [k for k in self.config.model_fields if k != "kind"]

    def make(self, cfg: LawConfig, setup: PartSetup) -> Any:
        """The part controller of one run (:func:`~nhmm.control.protocol.as_part_controller`)."""
        from nhmm.control.protocol import as_part_controller

        return as_part_controller(self.build(cfg, setup), setup)


_LAWS: dict[str, LawEntry] = {}
_state = {"builtins": False, "plugins": False}
_source: list[str] = []
"""The plug-in being loaded (its laws' source), innermost last."""


def law(
    kind: str,
    *,
    part: Part = "both",
    config: type[BaseModel] | None = None,
    time_reference: bool = False,
) -> Callable[[Any], Any]:
    """Register a law under ``kind`` (a decorator; returns what it decorates unchanged).

    Args:
        kind: The name scenario files give in ``kind``; letters, digits and ``_``.
        part: ``"platform"``, ``"arm"`` or ``"both"``.
        config: Its keys: a :class:`~nhmm.config_types.LawConfig` subclass; None: no keys.
        time_reference: ζr follows a reference in time (see :class:`LawEntry`).

    Raises:
        LawRegistrationError: ``kind`` is taken by another law, or is not a name, or
            ``part`` or ``config`` is not allowed.
    """

    def decorate(obj: Any) -> Any:
        register(kind, obj, part=part, config=config, time_reference=time_reference)
        return obj

    return decorate


def register(
    kind: str,
    obj: Any,
    *,
    part: Part = "both",
    config: type[BaseModel] | None = None,
    time_reference: bool = False,
) -> LawEntry:
    """:func:`law` as a call: register ``obj`` (a builder, or a class with ``from_config``)."""
    if not (isinstance(kind, str) and kind.replace("_", "").isalnum() and kind.isascii()):
        raise LawRegistrationError(f"law kind {kind!r}: letters, digits and '_' only")
    if part not in (*PARTS, "both"):
        raise LawRegistrationError(f"law {kind!r}: part = {part!r}; allowed platform, arm, both")
    if config is None:
        config = create_model(f"{kind}_config", __base__=LawConfig)
    if not (isinstance(config, type) and issubclass(config, LawConfig)):
        raise LawRegistrationError(
            f"law {kind!r}: config {config!r} must subclass nhmm.LawConfig (it declares 'kind')"
        )
    build = obj
    if inspect.isclass(obj):
        build = getattr(obj, "from_config", None) or _from_keys(obj)
    if not callable(build):
        raise LawRegistrationError(f"law {kind!r}: {obj!r} is not a builder (cfg, setup) -> law")
    module = getattr(obj, "__module__", "?")
    old = _LAWS.get(kind)
    if old is not None and (old.module, _qualname(old.build)) != (module, _qualname(build)):
        raise LawRegistrationError(
            f"law kind {kind!r} is taken by {old.module} ({old.source}); choose another name"
        )
    doc = inspect.getdoc(obj) or ""
    is_builtin = module.startswith("nhmm.") and not _source
    entry = LawEntry(
        kind=kind,
        part=part,
        config=config,
        build=build,
        source=_source[-1] if _source else (BUILTIN if is_builtin else module),
        module=module,
        summary=doc.splitlines()[0].rstrip(".") if doc else "",
        time_reference=time_reference,
    )
    _LAWS[kind] = entry
    return entry


def _from_keys(cls: type) -> Callable[[Any, PartSetup], Any]:
    """A class without ``from_config``: built as ``cls(**keys)`` (its config's keys)."""

    def build(cfg: LawConfig, setup: PartSetup) -> Any:
        return cls(**{k: v for k, v in cfg if k != "kind"})

    build.__qualname__ = f"{cls.__qualname__}.__init__"
    return build


def _qualname(fn: Any) -> str:
    return getattr(fn, "__qualname__", repr(fn))


def load_builtins() -> None:
    """Import every module of :mod:`nhmm.control` (their laws register), once."""
    if _state["builtins"]:
        return
    _state["builtins"] = True
    import nhmm.control as pkg

    for info in pkgutil.iter_modules(pkg.__path__):
        if not info.name.endswith("kernels"):  # numba modules hold no law
            importlib.import_module(f"{pkg.__name__}.{info.name}")


def load_plugins() -> None:
    """Import the ``nhmm.laws`` entry points of the installed distributions, once. One
    that fails is skipped with a :class:`~nhmm.errors.NhmmWarning` naming it.
    """
    load_builtins()
    if _state["plugins"]:
        return
    _state["plugins"] = True
    for ep in _plugin_entry_points():
        dist = ep.dist.name if ep.dist is not None else "an unknown distribution"
        _source.append(f"{dist} (entry point {ep.name} = {ep.value})")
        try:
            ep.load()
        except Exception as err:  # a plug-in's own error: say whose, go on without it
            warnings.warn(
                f"nhmm: the law plug-in {ep.name!r} = {ep.value!r} of distribution {dist!r} "
                f"(entry-point group {ENTRY_POINT_GROUP!r}) failed to load: "
                f"{type(err).__name__}: {err}; its laws are not registered",
                NhmmWarning,
                stacklevel=2,
            )
        finally:
            _source.pop()


def _plugin_entry_points() -> Any:
    """The installed distributions' entry points of :data:`ENTRY_POINT_GROUP`."""
    return metadata.entry_points(group=ENTRY_POINT_GROUP)


def entries(part: str | None = None, *, plugins: bool = True) -> list[LawEntry]:
    """The registered laws (of ``part``, if given), built-ins first, each in module order."""
    load_plugins() if plugins else load_builtins()
    out = [e for e in _LAWS.values() if part is None or part in e.parts]
    return sorted(out, key=lambda e: (e.source != BUILTIN, e.module, e.kind))


def kinds(part: str | None = None) -> list[str]:
    """The registered kinds (of ``part``)."""
    return [e.kind for e in entries(part)]


class UnknownLaw(ValueError):
    """No law of that kind for that part (the message lists the registered ones)."""


def lookup(kind: Any, part: str) -> LawEntry:
    """The law ``kind`` of ``part``; plug-ins are loaded when it is not built in.

    Raises:
        UnknownLaw: No such law for ``part`` (names the registered ones, the nearest).
    """
    load_builtins()
    entry = _LAWS.get(kind) if isinstance(kind, str) else None
    if entry is not None and part in entry.parts:
        return entry
    if entry is None:
        load_plugins()
        entry = _LAWS.get(kind) if isinstance(kind, str) else None
        if entry is not None and part in entry.parts:
            return entry
    names = kinds(part)
    if entry is not None:
        raise UnknownLaw(
            f"{kind!r} is a law of the {entry.part} only; {part} laws: {', '.join(names)}"
        )
    near = difflib.get_close_matches(str(kind), names, n=1, cutoff=0.6)
    hint = f"did you mean {near[0]!r}? " if near else ""
    raise UnknownLaw(
        f"no {part} law of kind {kind!r}; {hint}registered: {', '.join(names)} (nhmm list --laws)"
    )
