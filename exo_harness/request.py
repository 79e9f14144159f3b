"""A comparison's request: every option of ``exo compare`` (and of ``run_compare`` /
``run_compare_gaits``) resolved and checked once, before anything runs, into a frozen
:class:`CompareRequest` that the runners consume as it is.

What is checked here and nowhere else: the environment's own options (the knee exoskeleton's
contact model, rails, cycles, several gaits, best-found points), the controllers (registered or
``module:attribute``, each named once) and their parameters (the constructor's keywords, plain
values), the scenarios and seeds, the rails, the gaits (sets expanded, distinct names) and their
contact models, the best-found document's gait. Each error is a ``ValueError`` naming the option
as ``exo compare`` spells it.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.gait import library as gait_library
from exo_env.gait import list_shipped_gaits, load_gait
from exo_harness import envs as E
from exo_harness.harness import controller_factory, get_scenario, registered_controllers

DEFAULT_SEEDS = 5
# the knee exoskeleton's options, by their run_compare keyword and their exo compare flag
KNEE_ONLY = {
    "gaits": "--gaits",
    "contact": "--contact",
    "rails": "--rails",
    "best_found": "--best-found",
    "n_cycles": "--cycles",
}


# ------------------------------------------------------------------------------ controller parameters
def _keywords(factory: Callable[..., Any]) -> tuple[str, ...] | None:
    """The keyword parameters ``factory`` accepts, or None when it takes any (``**params``)."""
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):  # a builtin without a signature
        return None
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in sig.parameters.values()):
        return None
    return tuple(n for n, p in sig.parameters.items() if p.kind in kinds)


def accepted_params(controller: str, env: str = "knee-exo") -> tuple[str, ...] | None:
    """The constructor parameters of ``controller`` (a name, ``NAME@LABEL`` or ``module:attribute``),
    or None when they cannot be told: the factory's own keywords, or, for a factory that passes
    ``**params`` on (the registry's), those of the class of the controller it builds by default."""
    factory = controller_factory(controller, env)
    keys = _keywords(factory)
    if keys is not None or inspect.isclass(factory):
        return keys
    try:
        built = factory()
    except Exception:  # e.g. needs a parameter: the run's own construction reports what is wrong
        return None
    return _keywords(type(built))


def _plain_value(value: Any) -> bool:
    """A value JSON writes as given: null, bool, finite number, text, or lists / mappings of them
    (the settings hold the parameters verbatim, and no NaN or inf is written)."""
    if value is None or isinstance(value, (bool, int, str)):
        return True
    if isinstance(value, float):
        return bool(np.isfinite(value))
    if isinstance(value, (list, tuple)):
        return all(_plain_value(v) for v in value)
    if isinstance(value, Mapping):
        return all(isinstance(k, str) and _plain_value(v) for k, v in value.items())
    return False


def check_controller_params(
    controllers: Sequence[str], controller_params: Mapping[str, Mapping[str, Any]] | None, env: str = "knee-exo"
) -> dict[str, dict[str, Any]]:
    """``controller_params`` checked before any run: every controller among ``controllers``,
    every value a mapping with string keys that the controller's constructor accepts (the error
    names the controller, the key and the accepted keys). Returns a plain copy."""
    out: dict[str, dict[str, Any]] = {}
    for name, params in (controller_params or {}).items():
        if name not in controllers:
            raise ValueError(
                f"parameters given for controller {name!r}, which is not among those run: {', '.join(controllers)}"
            )
        if not isinstance(params, Mapping):
            raise ValueError(f"parameters of controller {name!r} must be a mapping, got {type(params).__name__}")
        bad = [k for k in params if not isinstance(k, str) or not k.isidentifier()]
        if bad:
            raise ValueError(f"controller {name!r}: parameter names must be identifiers, got {bad[0]!r}")
        accepted = accepted_params(name, env) if params else None
        unknown = [k for k in params if accepted is not None and k not in accepted]
        if unknown:
            raise ValueError(
                f"controller {name!r} has no parameter {unknown[0]!r}; its parameters: {', '.join(accepted or ())}"
            )
        for k, v in params.items():
            if not _plain_value(v):
                raise ValueError(
                    f"controller {name!r}: parameter {k!r} = {v!r} is not a finite number, bool, text, null, "
                    "or a list or mapping of them"
                )
        out[name] = dict(params)
    return out


def resolve_selection(
    controllers: Sequence[str] | None,
    scenarios: Sequence[str] | None,
    seeds: int | Sequence[int],
    env: str = "knee-exo",
) -> tuple[list[str], list[str], list[int]]:
    """(controllers, scenarios, seeds) of a comparison: the environment's default controllers
    and scenarios where none are given, every scenario checked, an int N of seeds as 0 … N-1."""
    controllers = list(controllers) if controllers else registered_controllers(env)
    if not controllers:
        raise ValueError(f"no controllers registered for {env}; name some with --controllers")
    scenarios = list(scenarios) if scenarios else list(E.profile(env).default_scenarios)
    for s in scenarios:
        get_scenario(s, env)
    if isinstance(seeds, (int, np.integer)):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        seeds = range(int(seeds))
    return controllers, scenarios, list(seeds)


# Named sets of gaits: every shipped gait, and the gait library's split by subject.
GAIT_SETS: dict[str, Callable[[], list[str]]] = {"all": list_shipped_gaits, **gait_library.GAIT_SETS}
PENDING_GAIT_SETS: tuple[str, ...] = ()


def expand_gaits(names: Sequence[str]) -> list[str]:
    """Gait arguments -> gait names or CSV paths: a set name (``all`` = every shipped gait), a
    shipped gait name or a path; duplicates (same file name) are an error."""
    out: list[str] = []
    for name in names:
        if name in GAIT_SETS:
            out += GAIT_SETS[name]()
        elif name in PENDING_GAIT_SETS:
            raise ValueError(
                f"--gaits {name}: the '{name}' split needs the gait library's train/test split, which "
                "is not shipped yet; name the gaits (shipped names or CSV paths) or use 'all'"
            )
        else:
            out.append(name)
    stems = [Path(g).stem for g in out]
    dupes = sorted({s for s in stems if stems.count(s) > 1})
    if dupes:
        raise ValueError(
            f"--gaits: several gaits named {', '.join(dupes)} (a gait is named by its file name; "
            "the per-gait folders and tables need distinct names)"
        )
    if not out:
        raise ValueError("--gaits: no gaits given")
    return out


def gait_contacts(
    gaits: Sequence[str], contact: str | Sequence[str] | None, scenarios: Sequence[str]
) -> tuple[list[str | None], list[str]]:
    """The contact model of each gait for the env (None: the gait's own) and its label for the
    tables: ``contact`` one per gait, else each gait's own (resolved here, before any run, when
    a scenario uses the GRF model, so that a gait without one is a clear error now)."""
    if contact is not None:
        contacts = [contact] if isinstance(contact, str) else list(contact)
        if len(contacts) != len(gaits):
            raise ValueError(
                f"--contact: give one contact model per gait ({len(gaits)}), got {len(contacts)}; "
                "without --contact each gait uses its own fitted model"
            )
        return [str(c) for c in contacts], [f"{c} (--contact)" for c in contacts]
    from exo_env.plant.contact import gait_contact_config

    if not any(get_scenario(s).env_kwargs().get("grf", "model") == "model" for s in scenarios):
        return [None] * len(gaits), ["not used (no GRF-model scenario)"] * len(gaits)
    labels = []
    for g in gaits:
        cycle = load_gait(g)
        own = gait_contact_config(cycle)
        labels.append(
            f"{cycle.meta['contact_params']} (sidecar 'contact_params')"
            if "contact_params" in cycle.meta
            else f"configs/contact/{Path(own).name}"
        )
    return [None] * len(gaits), labels


# ------------------------------------------------------------------------------ the request
@dataclasses.dataclass(frozen=True)
class CompareRequest:
    """One comparison, checked (:meth:`build`): ``controllers`` × ``scenarios`` × ``seeds`` on
    ``gait`` (or on each of ``gaits``, several: ``exo compare --gaits``) of ``env``, into ``out``.

    ``contacts`` holds each gait's contact model for the environment (None: the gait's own) and
    ``contact_labels`` their labels for the tables (several gaits; one gait: ``contact``);
    ``best_found_doc`` the loaded best-found document. The rest as :func:`run_compare` takes it."""

    out: Path
    env: str
    controllers: tuple[str, ...]
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...]
    gait: str
    gaits: tuple[str, ...] = ()
    n_cycles: int | None = None
    contact: str | None = None
    contacts: tuple[str | None, ...] = ()
    contact_labels: tuple[str, ...] = ()
    rails: int | None = None
    controller_params: Mapping[str, Mapping[str, Any]] = dataclasses.field(default_factory=dict)
    env_options: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    best_found: str | None = None
    best_found_doc: Mapping[str, Any] | None = None
    jobs: int | None = None
    backend: str = "local"
    overwrite: bool = False
    figures: bool = True
    figure_scenarios: tuple[str, ...] | None = None
    gait_figures: bool = False
    command: str = ""

    @property
    def env_overrides(self) -> dict[str, Any]:
        """The environment arguments of every run: the one gait's contact model, the rails, the
        environment's options (in that order, as the records write them)."""
        out: dict[str, Any] = {"contact": self.contact} if self.contact else {}
        if self.rails is not None:
            out["pressure_rails"] = int(self.rails)
        return {**out, **self.env_options}

    @property
    def several_gaits(self) -> bool:
        """A comparison over several gaits (the layout of :mod:`exo_harness.compare_gaits`)."""
        return len(self.gaits) > 1

    @property
    def points(self) -> int:
        """Parameter points over the scenarios (a swept scenario counts each of its points)."""
        prof = E.profile(self.env)
        return sum(len(prof.expand(prof.get_scenario(s))) for s in self.scenarios)

    @property
    def n_runs(self) -> int:
        return len(self.controllers) * self.points * len(self.seeds) * max(1, len(self.gaits))

    @classmethod
    def build(
        cls,
        out: str | Path,
        controllers: Sequence[str] | None = None,
        scenarios: Sequence[str] | None = None,
        gait: str | None = None,
        seeds: int | Sequence[int] = DEFAULT_SEEDS,
        n_cycles: int | None = None,
        contact: str | Sequence[str] | None = None,
        jobs: int | None = None,
        overwrite: bool = False,
        figures: bool = True,
        figure_scenarios: Sequence[str] | None = None,
        command: str = "",
        controller_params: Mapping[str, Mapping[str, Any]] | None = None,
        best_found: str | Path | None = None,
        rails: int | None = None,
        env: str = "knee-exo",
        backend: str = "local",
        env_options: Mapping[str, Any] | None = None,
        gaits: Sequence[str] | None = None,
        gait_figures: bool = False,
    ) -> CompareRequest:
        """Every option checked once (the module docstring); ``ValueError`` names the first bad one."""
        prof = E.profile(env)
        given = {"gaits": gaits, "contact": contact, "rails": rails, "best_found": best_found, "n_cycles": n_cycles}
        if env != "knee-exo":
            knee_only = [KNEE_ONLY[k] for k, v in given.items() if v is not None]
            if knee_only:
                raise ValueError(f"{', '.join(knee_only)}: knee-exo option(s), not for --env {env}")
        controllers, scenarios, seeds = resolve_selection(controllers, scenarios, seeds, env)
        if len(set(controllers)) != len(controllers):
            raise ValueError(
                f"--controllers names a controller twice ({' '.join(controllers)}); label a variant "
                "as NAME@LABEL (e.g. mpc-long@lag)"
            )
        controller_params = check_controller_params(controllers, controller_params, env)
        if rails is not None:
            from exo_env.plant.hydraulics import HydraulicParams

            try:  # a bad rail count fails here, naming pressure_rails, before any run
                HydraulicParams().with_rails(rails)
            except ValueError as exc:
                raise ValueError(f"--rails: {exc}") from None
        expanded: list[str] = []
        contacts: list[str | None] = []
        labels: list[str] = []
        if gaits:
            if rails is not None:
                raise ValueError("--rails is for a comparison on one gait (--gait)")
            if gait not in (None, prof.default_gait) or best_found is not None:
                raise ValueError("--gaits replaces --gait, and --best-found is for one gait: drop one")
            expanded = expand_gaits(gaits)
            if len(expanded) > 1:
                contacts, labels = gait_contacts(expanded, contact, scenarios)
            else:
                gait = expanded[0]
                contact = None if contact is None else gait_contacts(expanded, contact, [])[0][0]
                expanded = []
        elif gait_figures:
            raise ValueError("--gait-figures is for a comparison on several gaits (--gaits)")
        if expanded:  # several gaits: each its own contact model (contacts), none for every run
            contact = None
        elif not isinstance(contact, (str, type(None))):
            contact = list(contact)
            if len(contact) != 1:
                raise ValueError("--contact takes one model per gait (one gait: --gait)")
            contact = contact[0]
        gait = prof.default_gait if gait is None else str(gait)
        best_doc = None
        if best_found is not None:
            from exo_harness.best_found import load_best_found

            try:
                best_doc = load_best_found(best_found)
            except ValueError as exc:
                raise ValueError(f"--best-found: {exc}") from None
            gait_name = load_gait(gait).name
            if best_doc["gait"] != gait_name:
                raise ValueError(
                    f"--best-found: {best_found}: the best-found sequences were searched on gait "
                    f"{best_doc['gait']!r}, not on the compared gait {gait_name!r}"
                )
        return cls(
            out=Path(out),
            env=env,
            controllers=tuple(controllers),
            scenarios=tuple(scenarios),
            seeds=tuple(seeds),
            gait=gait,
            gaits=tuple(expanded),
            n_cycles=n_cycles,
            contact=str(contact) if contact else None,
            contacts=tuple(contacts),
            contact_labels=tuple(labels),
            rails=rails,
            controller_params=controller_params,
            env_options=dict(env_options or {}),
            best_found=None if best_found is None else str(best_found),
            best_found_doc=best_doc,
            jobs=jobs,
            backend=backend,
            overwrite=overwrite,
            figures=figures,
            figure_scenarios=None if figure_scenarios is None else tuple(figure_scenarios),
            gait_figures=gait_figures,
            command=command,
        )
