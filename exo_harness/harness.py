"""Evaluation harness: named scenarios, one run of a controller, and many runs in parallel.

A *run* is one controller on one environment configuration (scenario + gait + overrides) for
one seed. :func:`run_one` measures the controller's own compute time around every
``controller.act(obs)`` call (wall clock, ``time.perf_counter_ns``, and CPU time,
``time.process_time_ns``) and records one trace row per control step: every ``info`` key of the
environment under its own name (vectors flattened as ``pressures_0 … pressures_3``), plus
``decision_time_us`` and ``decision_cpu_us`` (NaN in the initial row: no decision) and the
controller's diagnostics as ``ctrl_NAME`` (see :func:`controller_diagnostics`). Every metric of
:func:`exo_harness.metrics.run_metrics` can be recomputed from that trace (with
``episode_steps`` = the record's ``config.env.n_steps_max``).

Before the timed episode the controller is reset, called ``warmup_acts`` times (default once: a
one-time JIT compilation is not a decision time) and reset again.

:func:`run_many` runs a list of :class:`RunSpec` serially or in worker processes; each run builds
a fresh environment and controller and resets them with its own seed, so the results
(everything but the timings) are identical whichever process ran them and in whatever order.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from exo_env.env import DEFAULT_GAIT
from exo_env.plant.jit import cache_holds
from exo_harness import envs as E
from exo_harness import registry as R
from exo_harness.jsonable import jsonable
from exo_harness.metrics import DECISION_CPU_COLUMN, DECISION_TIME_COLUMN
from exo_harness.run_errors import InvalidActionError, RunError
from exo_harness.scenario import Scenario
from exo_harness.trace import flatten_info


# ------------------------------------------------------------------------------ scenarios
def get_scenario(name: Any, env: str = "knee-exo") -> Any:
    """The scenario called ``name`` of environment ``env`` (a scenario object is returned as is)."""
    return E.profile(env).get_scenario(name)


# ------------------------------------------------------------------------------ controllers
# Controllers of this process only (any environment), tried before the registry
# (:mod:`exo_harness.registry`: entry points, ``module:attribute``); tests add theirs here.
EXTRA_CONTROLLERS: dict[str, Callable[..., Any]] = {}


def registered_controllers(env: str = "knee-exo") -> list[str]:
    """The names ``exo compare`` runs by default on ``env``: the registry's default controllers."""
    return R.default_controllers(env)


def available_controllers(env: str = "knee-exo") -> list[str]:
    """Every registered controller name for ``env`` (and this process's own)."""
    names = R.controller_names(env)
    return names + [n for n in EXTRA_CONTROLLERS if n not in names]


def controller_factory(name: str, env: str = "knee-exo") -> Callable[..., Any]:
    """The factory of ``name`` on ``env``: this process's own, a registered id or ``module:attribute``;
    a variant ``NAME@LABEL`` is NAME's factory (its runs carry the whole label)."""
    base, _ = R.split_variant(name)
    if base in EXTRA_CONTROLLERS:
        return EXTRA_CONTROLLERS[base]
    return R.resolve(base, env)


def make_controller(name: str, env: str = "knee-exo", **params: Any) -> Any:
    """Build the controller ``name`` (registered for ``env``, or ``package.module:attribute``)
    with keyword ``params``."""
    controller = controller_factory(name, env)(**params)
    for method in ("reset", "act"):
        if not callable(getattr(controller, method, None)):
            raise TypeError(f"controller {name!r} ({type(controller).__name__}) has no {method}() method")
    return controller


def required_preview_steps(controller: Any) -> int:
    """Reference preview the controller needs in its observation (optional attribute
    ``required_preview_steps``; an MPC with horizon NH needs NH)."""
    n = getattr(controller, "required_preview_steps", 0)
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 0:
        raise ValueError(
            f"controller {getattr(controller, 'name', controller)!r}: required_preview_steps must be "
            f"an integer >= 0, got {n!r}"
        )
    return int(n)


# environment arguments a controller may need for its observation layout (optional attribute
# ``required_env_options``): a policy trained with ``preview_torque`` sees the reference torque preview
ENV_OPTIONS = ("preview_torque",)


def required_env_options(controller: Any) -> dict[str, Any]:
    """The environment arguments the controller's observation layout needs (optional attribute
    ``required_env_options``, a mapping with keys of ``ENV_OPTIONS``)."""
    opts = getattr(controller, "required_env_options", None) or {}
    if not isinstance(opts, Mapping) or any(k not in ENV_OPTIONS for k in opts):
        raise ValueError(
            f"controller {getattr(controller, 'name', controller)!r}: required_env_options must be a mapping "
            f"with keys among {list(ENV_OPTIONS)}, got {opts!r}"
        )
    return dict(opts)


def controller_env_kwargs(spec: Any, controller: Any) -> dict[str, Any]:
    """The run's environment arguments with the controller's preview and observation options."""
    return {**spec.env_kwargs(required_preview_steps(controller)), **required_env_options(controller)}


# Scalar attributes a controller may expose about its last decision (read after the timed
# act()); recorded in the trace as ``ctrl_NAME`` (without the ``last_`` prefix).
DIAGNOSTIC_ATTRIBUTES = ("last_torque_reference_nm", "last_force_reference_n", "last_cost")


def controller_diagnostics(controller: Any) -> dict[str, float]:
    """``ctrl_*`` trace values: the controller's ``diagnostics`` mapping if it has one, and the
    :data:`DIAGNOSTIC_ATTRIBUTES` it exposes."""
    out: dict[str, float] = {}
    diagnostics = getattr(controller, "diagnostics", None)
    if isinstance(diagnostics, Mapping):
        out.update({f"ctrl_{k}": float(v) for k, v in diagnostics.items()})
    for attr in DIAGNOSTIC_ATTRIBUTES:
        v = getattr(controller, attr, None)
        if isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool):
            out[f"ctrl_{attr.removeprefix('last_')}"] = float(v)
    return out


# ------------------------------------------------------------------------------ run specification
@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run: ``controller`` (a registered name, or a variant ``NAME@LABEL`` of one) with
    ``controller_params`` on ``scenario`` with ``gait`` (shipped name or CSV path) for ``seed``.
    ``env_overrides`` are further KneeExoEnv arguments (e.g. ``dt``); ``label`` tags the run
    (sweeps: the parameter point)."""

    controller: str
    scenario: Scenario
    seed: int
    gait: str = DEFAULT_GAIT
    controller_params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    env_overrides: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    label: str = ""
    keep_trace: bool = True
    warmup_acts: int = 1  # act() calls before the episode (JIT compilation etc.), then reset again

    def __post_init__(self) -> None:
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        if not isinstance(self.warmup_acts, int) or self.warmup_acts < 0:
            raise ValueError(f"warmup_acts must be an integer >= 0, got {self.warmup_acts!r}")

    @property
    def env(self) -> str:
        """The harness key of the run's environment (its scenario's)."""
        return E.env_of_scenario(self.scenario)

    @property
    def tag(self) -> str:
        """``CONTROLLER__SCENARIO__SEED`` (with the label before the seed when set)."""
        # an outside controller named by import path: "pkg.mod:Class" -> "pkg.mod.Class" (a file name)
        parts = [self.controller.replace(":", "."), self.scenario.name]
        parts += ([self.label] if self.label else []) + [str(self.seed)]
        return "__".join(parts)

    def env_kwargs(self, preview_steps: int = 0) -> dict[str, Any]:
        """The environment's constructor arguments for this run."""
        return E.profile(self.env).env_kwargs(self, preview_steps)


def check_action(action: Any, n_rails: int, where: str) -> np.ndarray:
    """``action`` as 4 int64 rail indices in [0, n_rails - 1], or InvalidActionError naming
    ``where`` (controller, run and step) and what is wrong."""
    expected = f"expected 4 integer rail indices in [0, {n_rails - 1}] (chambers A, B, C, D)"
    try:
        a = np.asarray(action)
    except Exception:  # noqa: BLE001 - whatever it is, it is not an action
        raise InvalidActionError(f"{where}: invalid action {action!r}: {expected}") from None
    if a.shape != (4,):
        raise InvalidActionError(f"{where}: invalid action {action!r} of shape {a.shape}: {expected}")
    if a.dtype == bool:
        a = a.astype(np.int64)
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
        raise InvalidActionError(f"{where}: invalid action {action!r} of dtype {a.dtype}: {expected}")
    if np.issubdtype(a.dtype, np.floating):
        if not np.all(np.isfinite(a)) or not np.all(a == np.round(a)):
            raise InvalidActionError(f"{where}: invalid action {action!r} (non-integer entries): {expected}")
    a = a.astype(np.int64)
    if np.any(a < 0) or np.any(a >= n_rails):
        raise InvalidActionError(f"{where}: invalid action {action!r} (rail index out of range): {expected}")
    return a


# ------------------------------------------------------------------------------ one run
@dataclasses.dataclass
class RunOutcome:
    """The JSON record of a run (``controller, scenario, seed, gait, metrics, config`` …) and
    its trace columns (None when the spec did not keep it)."""

    spec: RunSpec
    record: dict[str, Any]
    trace: dict[str, np.ndarray] | None


def _env_for(kwargs: Mapping[str, Any], env: str = "knee-exo") -> Any:
    """A fresh environment for ``kwargs`` (about 10 ms): a run's result then depends on its spec
    alone, never on what the process ran before."""
    return E.profile(env).make_env(kwargs)


def _columns(rows: list[dict[str, float]]) -> dict[str, np.ndarray]:
    """Rows as columns over the union of their keys (in order of first appearance), NaN where a
    row lacks a key (e.g. the decision time of the initial row)."""
    names: dict[str, None] = {}
    for r in rows:
        names.update(dict.fromkeys(r))
    return {k: np.array([r.get(k, math.nan) for r in rows], dtype=float) for k in names}


def run_one(spec: RunSpec) -> RunOutcome:
    """Run ``spec``: build the controller and the environment, reset both with the seed, warm the
    controller up, reset it again, then one timed ``act`` and one ``step`` per control period
    until the episode ends."""
    try:
        return _run_one(spec)
    except (InvalidActionError, RunError):
        raise
    except Exception as exc:
        raise RunError(f"run {spec.tag}: {type(exc).__name__}: {exc}") from exc


def _run_one(spec: RunSpec) -> RunOutcome:
    wall0 = time.perf_counter()
    prof = E.profile(spec.env)
    controller = make_controller(spec.controller, spec.env, **dict(spec.controller_params))
    kwargs = controller_env_kwargs(spec, controller)
    env = prof.make_env(kwargs)

    obs, info = env.reset(seed=int(spec.seed))
    description = env.describe()
    controller.reset(int(spec.seed), description)
    if spec.warmup_acts:
        for _ in range(spec.warmup_acts):
            controller.act(obs.copy())
        controller.reset(int(spec.seed), description)  # the episode starts from a fresh controller

    rows = [flatten_info(info)]
    step = 0
    while True:
        view = obs.copy()  # the controller may not alter what the environment gave it
        cpu0 = time.process_time_ns()
        t0 = time.perf_counter_ns()  # innermost: the wall-clock time is the act() call alone
        action = controller.act(view)
        elapsed_ns = time.perf_counter_ns() - t0
        cpu_ns = time.process_time_ns() - cpu0
        where = f"controller {spec.controller!r} in run {spec.tag}, step {step} (t = {info['t']:.3f} s)"
        command = prof.check_action(action, env, where)
        obs, _, terminated, truncated, info = env.step(command)
        row = flatten_info(info)
        row[DECISION_TIME_COLUMN] = elapsed_ns / 1000.0  # µs
        row[DECISION_CPU_COLUMN] = cpu_ns / 1000.0
        row.update(controller_diagnostics(controller))
        rows.append(row)
        step += 1
        if terminated or truncated:
            break
    trace = _columns(rows)
    metrics = prof.run_metrics(trace, env, spec)
    physical = prof.physical_metrics(trace, env, spec)
    record = {
        "controller": spec.controller,
        "scenario": spec.scenario.name,
        "seed": int(spec.seed),
        "gait": prof.gait_name(env),
        "metrics": jsonable(metrics),  # JSON: a non-finite value becomes null
        "config": jsonable(
            {
                "env": prof.config_env(env, kwargs),
                "controller_params": dict(spec.controller_params),
                "scenario": prof.scenario_record(spec.scenario),
                "label": spec.label,
                "warmup_acts": spec.warmup_acts,
            }
        ),
        "n_steps": step,
        "terminated_by": prof.abnormal_end(info),
        "wall_time_s": time.perf_counter() - wall0,
    }
    if physical:  # e.g. the knee-exo GRF checks (not recomputable from the trace alone)
        record["physical"] = jsonable(physical)
    if spec.label:
        record["label"] = spec.label
    if spec.env != "knee-exo":
        record["env"] = spec.env
    return RunOutcome(spec, record, trace if spec.keep_trace else None)


# ------------------------------------------------------------------------------ many runs
ProgressFn = Callable[[int, int, RunOutcome, float], None]


PROGRESS_BAR = 20  # characters of the progress bar of each run's line


def print_progress(done: int, total: int, outcome: RunOutcome, elapsed_s: float, stream=None) -> None:
    """One line per finished run: count, the run, its headline metrics, elapsed time and ETA."""
    stream = stream or sys.stdout
    m = outcome.record["metrics"]
    eta = elapsed_s / done * (total - done)
    status = f"  TERMINATED ({outcome.record['terminated_by']})" if outcome.record["terminated_by"] else ""
    width = len(str(total))
    headline = E.profile(outcome.spec.env).progress_text(m)
    bar = "#" * round(PROGRESS_BAR * done / total)
    print(
        f"[{bar:<{PROGRESS_BAR}}] {done:{width}d}/{total} {outcome.spec.tag}: {headline}{status}  "
        f"(elapsed {elapsed_s:.0f} s, ETA {eta:.0f} s)",
        file=stream,
        flush=True,
    )


def _print_preparing(text: str) -> None:
    """What ``prepare`` does, as it starts it (a first run compiles for tens of seconds)."""
    print(f"  preparing: {text}", flush=True)


def default_jobs() -> int:
    """Worker processes by default: the CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def unavailable_scenarios(
    scenarios: Sequence[str],
    gait: str,
    env: str = "knee-exo",
    env_overrides: Mapping[str, Any] | None = None,
) -> dict[str, str]:
    """The scenarios among ``scenarios`` whose environment cannot be built on ``gait`` (name →
    the reason, the environment's own error): e.g. MedSwing's gait-driven plant for a walker
    without a gait-plant configuration, or a target set within a plant's reach that no constant
    torque lands on from this walker's toe-off. A comparison over the environment's default
    scenarios leaves them out and says so; a scenario named by the user still fails as it is."""
    prof = E.profile(env)
    out: dict[str, str] = {}
    for name in scenarios:
        scenario = prof.get_scenario(name)
        for label, point in prof.expand(scenario)[:1]:
            overrides = {**dict(env_overrides or {}), **point}
            spec = RunSpec("scenario-check", scenario, 0, gait=gait, env_overrides=overrides, label=label)
            try:
                prof.make_env(prof.env_kwargs(spec)).close()
            except ValueError as exc:  # the environment's configuration errors (ConfigError among them)
                out[str(name)] = str(exc)
    return out


def _check_spec(spec: RunSpec) -> None:
    """Build ``spec``'s controller and environment and take one step: configuration errors
    (controller parameters, environment arguments, gait files) are raised as they are, naming
    their cause; and everything the run needs is compiled."""
    prof = E.profile(spec.env)
    controller = make_controller(spec.controller, spec.env, **dict(spec.controller_params))
    env = prof.make_env(controller_env_kwargs(spec, controller))
    try:
        obs, _ = env.reset(seed=int(spec.seed))
        controller.reset(int(spec.seed), env.describe())
        where = f"controller {spec.controller!r} in run {spec.tag}, step 0"
        env.step(prof.check_action(controller.act(obs.copy()), env, where))
    except (InvalidActionError, RunError):
        raise
    except Exception as exc:
        raise RunError(f"run {spec.tag}: {type(exc).__name__}: {exc}") from exc


def _compile_controller(spec: RunSpec) -> str:
    """Compile ``spec``'s controller without stepping its environment (in a helper process, while
    the main process compiles the environment): the controller's first decision on the
    environment's initial-looking observation (zeros clipped into the space). Its compiled code
    lands in numba's cache, where the main process and the workers load it. Errors are left to
    :func:`_check_spec`, which reports them."""
    try:
        prof = E.profile(spec.env)
        controller = make_controller(spec.controller, spec.env, **dict(spec.controller_params))
        env = prof.make_env(controller_env_kwargs(spec, controller))
        controller.reset(int(spec.seed), env.describe())
        space = env.observation_space
        controller.act(np.clip(np.zeros(space.shape, dtype=space.dtype), space.low, space.high))
    except Exception as exc:  # reported by the check that follows
        return f"{spec.controller}: {type(exc).__name__}"
    return ""


def prepare(
    specs: Sequence[RunSpec],
    jobs: int = 1,
    progress: Callable[[str], None] | None = None,
    warm: Sequence[tuple[str, Callable[[], None]]] = (),
) -> None:
    """Check every spec before anything runs (controller names and parameters, environment
    arguments, gait files) and run each distinct controller once on its environment: errors are
    reported at once, and the simulator and the controllers are compiled here once, so that
    worker processes inherit or load the compiled code instead of compiling it each. Once the
    cache holds the compiled code, each controller and each environment configuration is checked
    once rather than every pairing of them.

    On a machine where this version was never compiled (numba's cache lacks the environment's
    kernel) and with ``jobs`` > 1, helper processes compile the controllers while this one
    compiles the environment, from the two ends of the list: the helpers take the controllers
    from the last one back, this process the checks from the first on, and a controller a helper
    has not started yet is compiled here instead (its task cancelled); one a helper is compiling
    is waited for and then loaded from the cache. The first run of a fresh install waits about
    half as long. ``progress(text)`` is told what is being compiled or checked.

    ``warm``: (what, compile) pairs of code that builds on the environment's kernels and runs
    after the runs (the leaderboard's best-found search): on a cold cache, this process calls
    each ``compile()`` right after the first check, while the helpers still compile the
    controllers, instead of leaving one core idle for it after the runs."""
    say = progress or (lambda _text: None)
    distinct: dict[str, RunSpec] = {}
    for spec in specs:
        key = json.dumps(
            [spec.env, spec.controller, jsonable(dict(spec.controller_params)), spec.env_kwargs()],
            sort_keys=True,
            default=str,
        )
        distinct.setdefault(key, spec)
    checks = list(distinct.values())
    first_of: dict[tuple[str, str], RunSpec] = {}
    for spec in checks:
        first_of.setdefault((spec.env, spec.controller), spec)
    kernels = {E.profile(s.env).compiled_kernel for s in checks}
    cold = any(k and not cache_holds(k) for k in kernels)
    pool, futures = None, {}
    helpers = list(first_of)[1:]
    if cold and jobs > 1 and helpers:
        say(
            f"compiling the simulator and {len(first_of)} controller(s) in {jobs} processes "
            "(once per installed version; numba caches the code)"
        )
        ctx = multiprocessing.get_context(_default_start_method())
        pool = concurrent.futures.ProcessPoolExecutor(max_workers=jobs - 1, mp_context=ctx)
        futures = {key: pool.submit(_compile_controller, first_of[key]) for key in reversed(helpers)}
    if not cold:
        # nothing to compile: each controller (with its parameters) and each environment
        # configuration checked once, not every pairing (a leaderboard's hundreds of runs pair a
        # dozen of each); one line instead of one per check
        seen: set[str] = set()
        covering = []
        for spec in checks:
            keys = {
                json.dumps([spec.env, spec.controller, jsonable(dict(spec.controller_params))], default=str),
                json.dumps([spec.env, spec.env_kwargs()], sort_keys=True, default=str),
            }
            if not keys <= seen:
                covering.append(spec)
                seen |= keys
        checks = covering
        say(f"checking {len(checks)} run configuration(s)")
    try:
        for i, spec in enumerate(checks):
            fut = futures.pop((spec.env, spec.controller), None)
            if fut is not None and not fut.cancel():
                fut.result()  # a helper compiled it (or is compiling it): wait, then load it
            if cold:  # compilation takes seconds per controller: say which run is being prepared
                compiling = first_of[(spec.env, spec.controller)] is spec
                say(f"checking {spec.tag} ({i + 1}/{len(checks)})" + (" and compiling it" if compiling else ""))
            _check_spec(spec)
            if cold and i == 0:  # the environment's kernels are compiled now
                for what, compile_fn in warm:
                    say(f"compiling {what} meanwhile")
                    compile_fn()
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)


def _default_start_method() -> str:
    if "torch" in sys.modules:
        return "spawn"
    return multiprocessing.get_start_method(allow_none=False)


def run_many(
    specs: Iterable[RunSpec],
    jobs: int | None = None,
    progress: ProgressFn | None = None,
    on_result: Callable[[RunOutcome], None] | None = None,
    mp_context: str | None = None,
    backend: str = "local",
    warm: Sequence[tuple[str, Callable[[], None]]] = (),
) -> list[RunOutcome]:
    """Run every spec; ``jobs`` worker processes (default: the CPU count; 1 = in this process).

    Results come back in the order of ``specs`` whatever order the runs finish in.
    ``progress(done, total, outcome, elapsed_s)`` and ``on_result(outcome)`` are called in this
    process as each run finishes. The first failing run stops the rest and raises.
    ``mp_context``: the multiprocessing start method (default: the platform's, but "spawn" once
    torch is loaded here: its thread pools do not survive a fork). With "spawn" a script that
    calls this must guard its entry point with ``if __name__ == "__main__":``.
    ``backend``: "local" (processes of this machine) or "ray" (Ray tasks, :mod:`exo_harness.ray_backend`;
    ``jobs`` = at most that many runs at a time, default: as many as the Ray runtime schedules).
    ``warm``: code to compile while the controllers compile (:func:`prepare`).
    """
    from exo_harness.ray_backend import check_backend

    check_backend(backend)  # before anything runs: an unknown backend, or Ray not installed
    specs = list(specs)
    if not specs:
        return []
    ray_jobs = None if jobs is None else int(jobs)
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    prepare(specs, jobs, progress=_print_preparing if progress is not None else None, warm=warm)
    results: list[RunOutcome | None] = [None] * len(specs)
    t0 = time.perf_counter()

    def finished(i: int, outcome: RunOutcome, done: int) -> None:
        results[i] = outcome
        if on_result is not None:
            on_result(outcome)
        if progress is not None:
            progress(done, len(specs), outcome, time.perf_counter() - t0)

    if backend == "ray":
        from exo_harness.ray_backend import run_on_ray

        run_on_ray(run_one, specs, ray_jobs, finished)
        return results  # type: ignore[return-value]

    if jobs == 1 or len(specs) == 1:
        for i, spec in enumerate(specs):
            finished(i, run_one(spec), i + 1)
        return results  # type: ignore[return-value]

    ctx = multiprocessing.get_context(mp_context or _default_start_method())
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(jobs, len(specs)), mp_context=ctx) as pool:
        futures = {pool.submit(run_one, spec): i for i, spec in enumerate(specs)}
        try:
            for done, fut in enumerate(concurrent.futures.as_completed(futures), start=1):
                finished(futures[fut], fut.result(), done)
        except BaseException:
            for fut in futures:
                fut.cancel()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    return results  # type: ignore[return-value]


def make_specs(
    controllers: Sequence[str],
    scenarios: Sequence[str | Scenario],
    seeds: Sequence[int],
    gait: str | None = None,
    n_cycles: int | None = None,
    keep_trace: bool = True,
    env_overrides: Mapping[str, Any] | None = None,
    controller_params: Mapping[str, Mapping[str, Any]] | None = None,
    env: str = "knee-exo",
) -> list[RunSpec]:
    """Every controller × scenario (× the scenario's parameter points) × seed, in that
    (deterministic) order, on environment ``env``; ``gait`` defaults to the environment's;
    ``env_overrides`` are further environment arguments for every run (e.g. ``contact`` for a
    user's gait), ``controller_params`` the constructor parameters of a controller by name (e.g.
    ``{"ppo": {"policy_dir": "runs/ppo"}}``). A scenario that sweeps a parameter (MedSwing's
    ``reference-sweep``) makes one run per point and seed, labelled with the point."""
    prof = E.profile(env)
    gait = prof.default_gait if gait is None else gait
    if not controllers:
        raise ValueError("no controllers given")
    if not scenarios:
        raise ValueError("no scenarios given")
    if not seeds:
        raise ValueError("no seeds given")
    if len(set(controllers)) != len(controllers):
        raise ValueError(f"a controller is named twice in {list(controllers)}; label a variant as NAME@LABEL")
    for name in controllers:
        controller_factory(name, env)  # an unknown name or a failing import names itself here
    params = dict(controller_params or {})
    for name, p in params.items():
        if name not in controllers:
            raise ValueError(f"parameters given for controller {name!r}, which is not among those run: {controllers}")
        if not isinstance(p, Mapping):
            raise ValueError(f"parameters of controller {name!r} must be a mapping, got {type(p).__name__}")
    resolved = [get_scenario(s, env) for s in scenarios]
    if n_cycles is not None:
        if not isinstance(n_cycles, int) or n_cycles < 1:
            raise ValueError(f"n_cycles must be an integer >= 1, got {n_cycles!r}")
        if not all("n_cycles" in s.env_kwargs() for s in resolved):
            raise ValueError(f"n_cycles applies to gait-cycle episodes; {env} has none")
        resolved = [s.with_kwargs(n_cycles=n_cycles) for s in resolved]
    return [
        RunSpec(
            controller=c,
            scenario=s,
            seed=int(seed),
            gait=str(gait),
            keep_trace=keep_trace,
            env_overrides={**dict(env_overrides or {}), **point},
            controller_params=dict(params.get(c, {})),
            label=label,
        )
        for c in controllers
        for s in resolved
        for label, point in prof.expand(s)
        for seed in seeds
    ]
