"""The trainer registry: ``exo train NAME`` → a training function, found like the controllers.

A package registers trainers through the entry-point group :data:`ENTRY_POINT_GROUP`; each
entry point names a function returning :class:`TrainerEntry` objects (or mappings with the same
fields)::

    # pyproject.toml of a package of one's own
    [project.entry-points."exo_harness.trainers"]
    mypkg = "mypkg.training:trainer_entries"

    # mypkg/training.py
    def trainer_entries():
        return [{"name": "my-sac", "entry_point": "mypkg.training:run", "env": "med-swing",
                 "default_config": "configs/my_sac.yaml"}]

The entry point is imported only when its trainer runs; it is called as
``run(config, out, resume=..., quiet=..., **params)`` and returns the run directory; a trainer
that learns from another controller (an expert, ``controllers=True``) also gets
``make_controller=``: the harness's factory ``make_controller(name, **params)``, so that it finds
the expert through the controller registry without importing its package. It raises
``ValueError`` for a configuration it refuses (the message names the file and the key) and
``agents.stop_signals.TrainingStopped`` (a ``KeyboardInterrupt``) when a stop signal ended the
run after it had written what it had. The project's own trainers (``agents.registry``) are
listed again in :data:`BUILTIN_PROVIDERS` for a source checkout without installed metadata.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from exo_harness.registry import env_keys, load_object, providers

ENTRY_POINT_GROUP = "exo_harness.trainers"
BUILTIN_PROVIDERS: tuple[str, ...] = ("agents.registry:trainer_entries",)


@dataclasses.dataclass(frozen=True)
class TrainerEntry:
    """A trainer id (``exo train NAME``), its function (``"module:attribute"`` or a callable), the
    environment key it trains for, its default configuration (a path, relative to the working
    directory), fixed keyword ``params`` of the call, whether ``--resume`` applies, whether it
    gets the controller factory (``controllers``), and the one-line ``description`` and the
    ``note`` (e.g. what is safe to load) its help shows."""

    name: str
    entry_point: str | Callable[..., Path]
    env: str
    default_config: str
    description: str = ""
    note: str = ""
    resumable: bool = False
    params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    controllers: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or any(c.isspace() for c in self.name):
            raise ValueError(f"a trainer name must be a non-empty string without spaces, got {self.name!r}")
        if self.env not in env_keys():
            raise ValueError(f"trainer {self.name!r}: env must be one of {list(env_keys())}, got {self.env!r}")
        if not (callable(self.entry_point) or (isinstance(self.entry_point, str) and ":" in self.entry_point)):
            raise ValueError(f"trainer {self.name!r}: entry_point must be 'module:attribute' or callable")
        object.__setattr__(self, "params", dict(self.params))

    def load(self) -> Callable[..., Path]:
        fn = self.entry_point if callable(self.entry_point) else load_object(self.entry_point)
        if not callable(fn):
            raise ValueError(f"trainer {self.name!r}: {self.entry_point!r} is not callable")
        return fn


_table: dict[str, TrainerEntry] | None = None


def trainers() -> dict[str, TrainerEntry]:
    """Every registered trainer by name (the project's first); a name given twice is an error
    naming both providers."""
    global _table
    if _table is None:
        table: dict[str, TrainerEntry] = {}
        origin: dict[str, str] = {}
        for source, provide in providers(ENTRY_POINT_GROUP, BUILTIN_PROVIDERS):
            for item in provide():
                if isinstance(item, TrainerEntry):
                    entry = item
                elif isinstance(item, Mapping):
                    try:
                        entry = TrainerEntry(**dict(item))
                    except TypeError as exc:
                        raise ValueError(f"{source}: bad trainer entry {dict(item)!r}: {exc}") from None
                else:
                    raise ValueError(f"{source}: a trainer entry must be a TrainerEntry or a mapping, got {item!r}")
                if entry.name in table:
                    raise ValueError(f"trainer {entry.name!r} registered twice: by {origin[entry.name]} and {source}")
                table[entry.name] = entry
                origin[entry.name] = source
        _table = table
    return _table


def trainer(name: str) -> TrainerEntry:
    """The entry of trainer ``name``; ValueError listing the registered ones."""
    found = trainers().get(name)
    if found is None:
        raise ValueError(f"unknown trainer {name!r}; registered: {', '.join(trainers()) or 'none'}")
    return found


def run(name: str, config: str | Path | None, out: str | Path, *, resume: bool = False, quiet: bool = False) -> Path:
    """Run trainer ``name`` with ``config`` (None: its default) into ``out``; returns the run
    directory. ``resume`` for a trainer that cannot resume is a ValueError."""
    entry = trainer(name)
    if resume and not entry.resumable:
        raise ValueError(f"trainer {name!r} cannot resume (--resume); its runs start afresh")
    fn = entry.load()
    extra: dict[str, Any] = {}
    if entry.controllers:
        from exo_harness.harness import make_controller

        extra["make_controller"] = lambda name, **params: make_controller(name, entry.env, **params)
    return fn(config or entry.default_config, out, resume=resume, quiet=quiet, **entry.params, **extra)
