"""The controller registry: controller ids → factories, per environment, resolved when used.

Like Gymnasium's environment registry, an entry names its factory by a string
``"package.module:attribute"`` that is imported only when the controller is built, so listing
the controllers never imports them. Packages register theirs through the Python entry-point
group :data:`ENTRY_POINT_GROUP`; each entry point names a function that returns
:class:`ControllerEntry` objects (or mappings with the same fields)::

    # pyproject.toml of a package of one's own
    [project.entry-points."exo_harness.controllers"]
    mypkg = "mypkg.controllers:controller_entries"

    # mypkg/controllers.py
    def controller_entries():
        return [{"name": "my-pd", "entry_point": "mypkg.pd:MyPD", "envs": ["med-swing"]}]

Without installing anything, ``exo compare --controllers mypkg.module:MyController`` imports
the class (or factory) directly (:func:`resolve`).

The project's own ``baselines`` and ``agents`` register the same way (their entry points are in
the project's pyproject; :data:`BUILTIN_PROVIDERS` lists them again so that a source checkout
without installed metadata finds them too). A provider whose package is absent is skipped.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import importlib.metadata
import importlib.util
import re
from collections.abc import Callable, Iterable, Mapping
from typing import Any

ENTRY_POINT_GROUP = "exo_harness.controllers"

#: The project's environment keys (``exo compare --env``) and their Gymnasium ids.
ENV_IDS: dict[str, str] = {"knee-exo": "exo_env/KneeExo-v0", "med-swing": "exo_env/MedSwing-v0"}
#: Entry points of other packages' environments: name = the harness key, value = its profile
#: class (``"module:Class"``, a subclass of :class:`exo_harness.envs.EnvProfile`).
ENV_ENTRY_POINT_GROUP = "exo_harness.environments"


@functools.lru_cache(maxsize=1)
def env_keys() -> tuple[str, ...]:
    """Every environment key: the project's, then those other packages register (their entry
    points' names, read once per process; nothing is imported)."""
    plugins = sorted(ep.name for ep in importlib.metadata.entry_points(group=ENV_ENTRY_POINT_GROUP))
    return tuple(ENV_IDS) + tuple(k for k in plugins if k not in ENV_IDS)


#: ``NAME@LABEL``: controller NAME under another label (a variant with its own parameters).
VARIANT_SEP = "@"
_LABEL_RE = re.compile(r"[A-Za-z0-9_.+-]+")

#: The project's own providers (also installed as entry points of :data:`ENTRY_POINT_GROUP`).
BUILTIN_PROVIDERS: tuple[str, ...] = (
    "baselines.registry:controller_entries",
    "baselines.med_registry:controller_entries",
    "agents.registry:controller_entries",
)


#: What kind of controller an entry is (``exo leaderboard`` compares every controller with the
#: best of the "mpc" family): PD with force switching, model-predictive, learned, an MPC + RL
#: hybrid, or a reference (feed-forward) controller.
FAMILIES = ("", "pd", "mpc", "learned", "hybrid", "reference")


@dataclasses.dataclass(frozen=True)
class ControllerEntry:
    """A controller id, its factory (``"module:attribute"`` or a callable taking keyword
    parameters), the environment keys it runs on, and whether ``exo compare`` runs it by
    default (``default=False``: on request only, e.g. a diagnostic controller).

    ``family`` (:data:`FAMILIES`) says what kind of controller it is; ``provenance`` what its
    parameters (or, for a learned controller, its training and checkpoint) were tuned and
    selected on, as ``exo_harness.protocol`` reads it: ``{"tuned_on": {"gaits": [...],
    "seeds": [[lo, hi], ...], "note": "..."}, "selected_on": {...}, "source": "..."}`` (docs/PROTOCOL.md).
    """

    name: str
    entry_point: str | Callable[..., Any]
    envs: tuple[str, ...]
    default: bool = True
    description: str = ""
    family: str = ""
    provenance: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or ":" in self.name or VARIANT_SEP in self.name:
            raise ValueError(
                f"controller id must be a non-empty string without ':' or {VARIANT_SEP!r}, got {self.name!r}"
            )
        envs = (self.envs,) if isinstance(self.envs, str) else tuple(self.envs)
        unknown = [e for e in envs if e not in env_keys()]
        if not envs or unknown:
            raise ValueError(f"controller {self.name!r}: envs must be among {list(env_keys())}, got {self.envs!r}")
        object.__setattr__(self, "envs", envs)
        if self.family not in FAMILIES:
            raise ValueError(f"controller {self.name!r}: family must be one of {FAMILIES}, got {self.family!r}")
        if self.provenance is not None and not isinstance(self.provenance, Mapping):
            raise ValueError(f"controller {self.name!r}: provenance must be a mapping, got {self.provenance!r}")
        if not (callable(self.entry_point) or (isinstance(self.entry_point, str) and ":" in self.entry_point)):
            raise ValueError(
                f"controller {self.name!r}: entry_point must be 'module:attribute' or a callable, "
                f"got {self.entry_point!r}"
            )

    def load(self) -> Callable[..., Any]:
        """The factory (imports its module now)."""
        return self.entry_point if callable(self.entry_point) else load_object(self.entry_point)


def load_object(path: str) -> Any:
    """``"package.module:attribute.sub"`` imported; errors name the path and what is missing."""
    module_name, sep, attr = path.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"{path!r} is not of the form 'package.module:attribute'")
    try:
        obj: Any = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f"cannot import module {module_name!r} of {path!r}: {exc}") from None
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ValueError(f"module {module_name!r} has no attribute {attr!r} (from {path!r})") from None
    return obj


# ------------------------------------------------------------------------------ the table
_entries: dict[tuple[str, str], ControllerEntry] | None = None  # (env, name) -> entry
_registered: list[ControllerEntry] = []  # register() calls of this process


def _as_entry(item: ControllerEntry | Mapping[str, Any], source: str) -> ControllerEntry:
    if isinstance(item, ControllerEntry):
        return item
    if isinstance(item, Mapping):
        try:
            return ControllerEntry(**dict(item))
        except TypeError as exc:
            raise ValueError(f"{source}: bad controller entry {dict(item)!r}: {exc}") from None
    raise ValueError(f"{source}: a controller entry must be a ControllerEntry or a mapping, got {item!r}")


def providers(
    group: str = ENTRY_POINT_GROUP, builtin: tuple[str, ...] = BUILTIN_PROVIDERS
) -> list[tuple[str, Callable[[], Iterable[Any]]]]:
    """(source, function) of every provider of the entry-point ``group``: the installed entry
    points, then the ``builtin`` ones not among them; built-in providers whose package is
    absent are left out. (Also the trainers' registry, ``exo_harness.trainers``.)"""
    out: list[tuple[str, Callable[[], Iterable[Any]]]] = []
    seen: set[str] = set()
    order = {v: i for i, v in enumerate(builtin)}  # the project's own first, in this order
    eps = sorted(importlib.metadata.entry_points(group=group), key=lambda e: (order.get(e.value, len(order)), e.name))
    for ep in eps:
        seen.add(ep.value)

        def loaded(ep=ep):
            return ep.load()()

        out.append((f"entry point {ep.name} = {ep.value}", loaded))
    for value in builtin:  # a source checkout without installed metadata
        if value in seen:
            continue
        module = value.partition(":")[0]
        if importlib.util.find_spec(module.partition(".")[0]) is None:
            continue

        def builtin(value=value):
            return load_object(value)()

        out.append((value, builtin))
    return out


def _table() -> dict[tuple[str, str], ControllerEntry]:
    global _entries
    if _entries is None:
        table: dict[tuple[str, str], ControllerEntry] = {}
        for source, provide in providers():
            try:
                items = list(provide())
            except ModuleNotFoundError as exc:
                if exc.name and exc.name.partition(".")[0] in source:
                    continue  # a provider of an optional package that is absent
                raise ValueError(f"controller provider {source}: {exc}") from exc
            except Exception as exc:  # a broken provider names itself, not just its error
                raise ValueError(f"controller provider {source}: {type(exc).__name__}: {exc}") from exc
            for item in items:
                _add(table, _as_entry(item, source), source)
        for entry in _registered:
            _add(table, entry, "register()", override=True)
        _entries = table
    return _entries


def _add(
    table: dict[tuple[str, str], ControllerEntry], entry: ControllerEntry, source: str, override: bool = False
) -> None:
    for env in entry.envs:
        key = (env, entry.name)
        if key in table and not override and table[key].entry_point != entry.entry_point:
            raise ValueError(
                f"{source}: controller {entry.name!r} for {env!r} is registered twice "
                f"({table[key].entry_point!r} and {entry.entry_point!r})"
            )
        table[key] = entry


def register(
    name: str,
    entry_point: str | Callable[..., Any],
    envs: Iterable[str] | str,
    default: bool = True,
    description: str = "",
) -> ControllerEntry:
    """Register a controller in this process (replaces an entry of the same id and env)."""
    entry = ControllerEntry(name, entry_point, tuple([envs] if isinstance(envs, str) else envs), default, description)
    _registered.append(entry)
    if _entries is not None:
        _add(_entries, entry, "register()", override=True)
    return entry


def reload() -> None:
    """Forget the loaded table (the providers are asked again at the next lookup)."""
    global _entries
    _entries = None


def check_env(env: str) -> str:
    if env not in env_keys():
        raise ValueError(f"unknown environment {env!r}; valid: {', '.join(env_keys())}")
    return env


def entries(env: str) -> list[ControllerEntry]:
    """Every controller registered for ``env``, in registration order."""
    check_env(env)
    return [e for (e_env, _), e in _table().items() if e_env == env]


def entry(env: str, name: str) -> ControllerEntry | None:
    """The registered entry of controller ``name`` on ``env`` (a variant ``NAME@LABEL``: NAME's),
    None for an outside ``module:attribute`` controller or an unknown id."""
    check_env(env)
    base, _ = split_variant(name)
    return None if is_import_path(base) else _table().get((env, base))


def default_controllers(env: str) -> list[str]:
    """The ids ``exo compare --env ENV`` runs when none are named."""
    return [e.name for e in entries(env) if e.default]


def controller_names(env: str) -> list[str]:
    """Every id registered for ``env`` (defaults first)."""
    es = entries(env)
    return [e.name for e in es if e.default] + [e.name for e in es if not e.default]


def is_import_path(name: str) -> bool:
    """``name`` names an outside controller by import (``package.module:attribute``)."""
    return ":" in name


def split_variant(name: str) -> tuple[str, str]:
    """``"mpc-long@lag"`` -> ``("mpc-long", "lag")``; a name without a label -> ``(name, "")``.

    A variant runs controller NAME under the label ``NAME@LABEL`` (in run tags and tables), so
    that one comparison can hold the same controller with two parameter settings."""
    base, sep, label = name.rpartition(VARIANT_SEP)
    if not sep:
        return name, ""
    if not base or not _LABEL_RE.fullmatch(label):
        raise ValueError(
            f"controller {name!r}: a variant is NAME{VARIANT_SEP}LABEL with a label of letters, digits and '_.+-'"
        )
    return base, label


def resolve(name: str, env: str) -> Callable[..., Any]:
    """The factory of controller ``name`` on ``env``: a registered id, or ``module:attribute``
    (a controller class or a function returning a controller; a class attribute ``envs``, if
    present, lists the environment keys it supports). ``NAME@LABEL`` resolves NAME
    (:func:`split_variant`)."""
    check_env(env)
    name, _ = split_variant(name)
    if is_import_path(name):
        factory = load_object(name)
        if not callable(factory):
            raise ValueError(f"{name!r} is not callable (a controller class or factory)")
        supported = getattr(factory, "envs", None)
        if supported is not None and env not in tuple(supported):
            raise ValueError(f"controller {name!r} supports the environments {list(supported)}, not {env!r}")
        return factory
    entry = _table().get((env, name))
    if entry is None:
        elsewhere = [e_env for (e_env, n) in _table() if n == name]
        hint = f" (it is registered for {', '.join(elsewhere)}; use --env)" if elsewhere else ""
        raise ValueError(
            f"unknown controller {name!r} for {env!r}{hint}; valid controllers: {', '.join(controller_names(env))}, "
            "or 'package.module:attribute' for one of your own"
        )
    return entry.load()
