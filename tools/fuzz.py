"""``python -m tools.fuzz``: random configurations and adversarial valve-command streams against the
single and the vectorised environment, counting everything that must never happen.

Every configuration is drawn inside the documented ranges (the parameter groups' ``low`` /
``high``, the constructor's argument ranges): each parameter keeps its nominal value or, with
probability ``P_PERTURB``, is changed: in a third of the configurations ("wild") drawn across
its whole range (log-uniform where the range spans decades), in the others scaled by a factor
in [0.8, 1.25] (clipped into the range). A configuration the constructor rejects (a check across fields, e.g. rails not
increasing) is counted and redrawn. Each episode then follows one action stream:

* ``random``: uniform random rail indices every step;
* ``bang-bang``: all chambers to the lowest, then all to the highest rail, alternating every
  few steps (a random block length);
* ``toggle``: every chamber switches rail every step (the largest switching rate possible);
* ``max-force`` / ``min-force``: the command of the highest / lowest force level held;
* ``extreme``: one random constant command of extreme rails (0 or top) per chamber;
* ``walk``: a random walk of the force level (one level up or down per step).

Counted: non-finite observations, rewards and info values; observations outside the
observation space; exceptions (type and message); terminations by reason; the chamber-pressure
and piston-position extremes (relative to the highest rail and to the stroke). The run is
reproducible from its seed.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.env import KneeExoEnv
from exo_env.params import ConfigError, ParamGroup
from exo_env.plant.contact import ContactParams
from exo_env.plant.hydraulics import MAX_RAILS, HydraulicParams
from exo_env.plant.leg import LegParams
from exo_env.plant.transmission import TransmissionParams
from exo_env.sensors import NOISE_STD_MAX

P_PERTURB = 0.3  # chance that a parameter leaves its nominal value
MILD = 1.25  # the largest factor of a "mild" perturbation
WILD_SHARE = 1 / 3  # configurations whose perturbed parameters span their whole ranges
STEPS_PER_CONFIG = 5000  # environment steps (single) or sub-steps (vector) per configuration
VECTOR_SHARE = 0.25  # fraction of configurations run through the vectorised environment
VECTOR_ENVS = 4
STREAMS = ("random", "bang-bang", "toggle", "max-force", "min-force", "extreme", "walk")
GAITS = ("opensim_subject01",)


# ------------------------------------------------------------------------------ configurations
def _draw_in_range(rng: np.random.Generator, low: float, high: float, low_open: bool) -> float:
    """A value in the range: log-uniform when it spans more than two decades of positive
    numbers (an open zero bound starts at 1e-6 of the top), else uniform."""
    lo = low if low > 0 or not low_open else high * 1e-6
    if lo > 0 and high / lo > 100.0:
        return float(math.exp(rng.uniform(math.log(lo), math.log(high))))
    x = float(rng.uniform(lo, high))
    return x if not (low_open and x == low) else high


def random_group(rng: np.random.Generator, group: type[ParamGroup], nominal: ParamGroup, wild: bool) -> ParamGroup:
    """``nominal`` with each numeric field perturbed with probability P_PERTURB: across its whole
    range (``wild``) or by a factor in [0.8, 1.25] clipped into the range."""
    changes: dict[str, Any] = {}
    for f in dataclasses.fields(group):
        meta = f.metadata
        if meta.get("kind") != "num" or rng.random() >= P_PERTURB:
            continue
        lo, hi, lo_open = meta["low"], meta["high"], meta.get("low_open", False)
        if wild:
            changes[f.name] = _draw_in_range(rng, lo, hi, lo_open)
        else:
            x = getattr(nominal, f.name) * float(math.exp(rng.uniform(-math.log(MILD), math.log(MILD))))
            x = min(max(x, lo), hi)
            changes[f.name] = x if not (lo_open and x == lo) else getattr(nominal, f.name)
    if group is HydraulicParams and wild and rng.random() < P_PERTURB:
        low_bar = float(math.exp(rng.uniform(math.log(0.05), math.log(20.0))))
        changes["rail_pressures_bar"] = (low_bar, float(rng.uniform(max(2 * low_bar, 20.0), 1000.0)))
    return nominal.replace(**changes) if changes else nominal


def random_config(rng: np.random.Generator, nominal: bool = False) -> dict[str, Any]:
    """Keyword arguments of ``KneeExoEnv`` drawn inside the documented ranges (a third of the
    plants with parameters drawn across their whole ranges, the others near the shipped ones);
    ``nominal``: the default configuration (the shipped plant, only the seed varies)."""
    if nominal:
        return {}
    wild = rng.random() < WILD_SHARE
    grf = str(rng.choice(["model", "data", "none"], p=[0.6, 0.2, 0.2]))
    kw: dict[str, Any] = {
        "gait": str(rng.choice(GAITS)),
        "grf": grf,
        "torque_sensor": bool(rng.random() < 0.7),
        "n_cycles": int(rng.integers(1, 4)),
        "pressure_rails": int(rng.choice([2, 2, 3, 4, MAX_RAILS])),
        "dt": float(math.exp(rng.uniform(math.log(1e-4), math.log(0.1)))) if rng.random() < 0.5 else 0.01,
        "preview_steps": int(rng.integers(0, 6)),
        "max_angle_error_deg": float(rng.uniform(1.0, 180.0)) if rng.random() < 0.5 else 20.0,
        "reward_weights": tuple(float(x) for x in rng.uniform(0.0, 100.0, size=int(rng.choice([3, 4])))),
    }
    noise = rng.random()
    if noise < 0.6:
        kw["noise"] = str(rng.choice(["none", "small", "large"]))
    else:
        kw["noise"] = {k: float(rng.uniform(0.0, hi)) for k, hi in NOISE_STD_MAX.items()}
    kw["hydraulics"] = random_group(rng, HydraulicParams, HydraulicParams.load("default"), wild)
    kw["transmission"] = random_group(rng, TransmissionParams, TransmissionParams.load("default"), wild)
    kw["leg"] = random_group(rng, LegParams, LegParams.load(kw["gait"]), wild)
    if grf == "model":
        kw["contact"] = random_group(rng, ContactParams, ContactParams.load(kw["gait"]), wild)
    if rng.random() < 0.2:
        mech = float(math.exp(rng.uniform(math.log(1e-3), math.log(4e-3))))
        kw["integrator"] = {
            "mech_step_s": mech,
            "chamber_step_s": mech / 2,
            "valve_step_s": mech / 8,
            "settle_step_s": mech / 6,
            "settle_window_s": float(rng.uniform(0.0, 0.01)),
        }
    if rng.random() < 0.15:
        kw["randomize"] = {
            "noise_level": (0.0, 1.0),
            "random_phase": True,
            "mass_spread": 0.2,
            "friction_spread": 0.5,
            "cadence": (0.8, 1.2),
        }
    elif rng.random() < 0.3:
        kw["randomize"] = {"random_phase": True}
    return kw


def describe_config(kw: dict[str, Any]) -> dict[str, Any]:
    """A JSON-friendly copy of a configuration (parameter groups as their changed fields)."""
    out: dict[str, Any] = {}
    for k, v in kw.items():
        if isinstance(v, ParamGroup):
            nominal = type(v)() if not isinstance(v, (LegParams, ContactParams)) else None
            out[k] = {f: x for f, x in v.to_dict().items() if nominal is None or x != getattr(nominal, f)}
        else:
            out[k] = v
    return out


# ------------------------------------------------------------------------------ action streams
class ActionStream:
    """One episode's adversarial valve commands (``next()`` gives an int64 vector of 4)."""

    def __init__(self, kind: str, rng: np.random.Generator, n_rails: int, level_commands: np.ndarray) -> None:
        self.kind, self.rng, self.top, self.levels = kind, rng, n_rails - 1, level_commands
        self.k = 0
        self.block = int(rng.integers(1, 20))
        self.level = int(rng.integers(0, len(level_commands)))
        self.const = rng.choice([0, self.top], size=4).astype(np.int64)

    def next(self) -> np.ndarray:
        k, top = self.k, self.top
        self.k += 1
        if self.kind == "random":
            return self.rng.integers(0, top + 1, size=4)
        if self.kind == "bang-bang":
            return np.full(4, top if (k // self.block) % 2 else 0, dtype=np.int64)
        if self.kind == "toggle":
            return np.array([top, 0, top, 0] if k % 2 else [0, top, 0, top], dtype=np.int64)
        if self.kind == "max-force":
            return self.levels[-1]
        if self.kind == "min-force":
            return self.levels[0]
        if self.kind == "extreme":
            return self.const
        self.level = int(np.clip(self.level + self.rng.choice([-1, 1]), 0, len(self.levels) - 1))
        return self.levels[self.level]


# ------------------------------------------------------------------------------ the tally
@dataclasses.dataclass
class Tally:
    """What the fuzz run saw (all counts over single-env steps and vector sub-steps)."""

    steps: int = 0
    single_steps: int = 0
    vector_substeps: int = 0
    episodes: int = 0
    configs: int = 0
    rejected_configs: int = 0
    non_finite_obs: int = 0
    non_finite_reward: int = 0
    non_finite_info: int = 0
    out_of_space_obs: int = 0
    exceptions: int = 0
    exception_samples: list = dataclasses.field(default_factory=list)
    terminations: Counter = dataclasses.field(default_factory=Counter)
    streams: Counter = dataclasses.field(default_factory=Counter)
    # extremes over the steps that did not end their episode
    max_pressure_over_hp: float = 0.0  # max chamber pressure / highest rail
    max_pressure_over_hp_nominal: float = 0.0  # the same on the shipped hydraulics
    max_pressure_over_hp_by_stream: dict = dataclasses.field(default_factory=dict)
    min_pressure_over_lp: float = math.inf  # min chamber pressure / lowest rail
    min_piston_over_stroke: float = math.inf  # piston position / stroke (0..1 inside)
    max_piston_over_stroke: float = -math.inf
    max_abs_reward: float = 0.0

    @property
    def bad(self) -> int:
        """Events that must never happen."""
        return (
            self.non_finite_obs
            + self.non_finite_reward
            + self.non_finite_info
            + self.out_of_space_obs
            + self.exceptions
        )

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["terminations"], d["streams"] = dict(self.terminations), dict(self.streams)
        d["bad"] = self.bad
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}

    def exception(self, where: str, exc: BaseException, config: dict[str, Any]) -> None:
        self.exceptions += 1
        if len(self.exception_samples) < 10:
            self.exception_samples.append(
                {
                    "where": where,
                    "type": type(exc).__name__,
                    "message": str(exc)[:500],
                    "config": describe_config(config),
                }
            )


def _check_step(
    t: Tally,
    space,
    obs: np.ndarray,
    reward: float,
    info: dict[str, Any] | None,
    hp: HydraulicParams,
    nominal_hyd: bool,
    terminal: bool = False,
    stream: str = "",
) -> None:
    """Count what must never happen; the pressure and piston extremes come from the steps that
    continue an episode (``terminal`` for the others: a terminating step's state may have run
    away, which is why it ends, and a reset state is the configuration's, not a response)."""
    if not np.isfinite(obs).all():
        t.non_finite_obs += 1
    elif obs.dtype != space.dtype or obs.shape != space.shape or (obs < space.low).any() or (obs > space.high).any():
        t.out_of_space_obs += 1
    if not math.isfinite(reward):
        t.non_finite_reward += 1
    else:
        t.max_abs_reward = max(t.max_abs_reward, abs(reward))
    if info is None or terminal:
        return
    for _key, value in info.items():
        if isinstance(value, float):
            ok = math.isfinite(value)
        elif isinstance(value, np.ndarray):
            ok = bool(np.isfinite(value).all())
        else:  # ints and the termination reason
            continue
        if not ok:
            t.non_finite_info += 1
            return
    p = info["pressures"]
    ratio = float(p.max()) / hp.rails_pa[-1]
    t.max_pressure_over_hp = max(t.max_pressure_over_hp, ratio)
    if stream:
        t.max_pressure_over_hp_by_stream[stream] = max(t.max_pressure_over_hp_by_stream.get(stream, 0.0), ratio)
    if nominal_hyd:
        t.max_pressure_over_hp_nominal = max(t.max_pressure_over_hp_nominal, ratio)
    t.min_pressure_over_lp = min(t.min_pressure_over_lp, float(p.min()) / hp.rails_pa[0])
    z = info["piston_position"] / hp.stroke_ab_m
    t.min_piston_over_stroke = min(t.min_piston_over_stroke, z)
    t.max_piston_over_stroke = max(t.max_piston_over_stroke, z)


# ------------------------------------------------------------------------------ runners
def _new_stream(rng: np.random.Generator, env: KneeExoEnv, t: Tally) -> ActionStream:
    kind = str(rng.choice(STREAMS))
    t.streams[kind] += 1
    return ActionStream(kind, rng, env.hydraulics.n_rails, env.plant.levels.commands.astype(np.int64))


def _run_single(kw: dict[str, Any], n_steps: int, rng: np.random.Generator, t: Tally, nominal_hyd: bool) -> None:
    env = KneeExoEnv(**kw)
    hp, space = env.hydraulics, env.observation_space
    try:
        obs, info = env.reset(seed=int(rng.integers(2**31)))
        _check_step(t, space, obs, 0.0, info, hp, nominal_hyd, True)
        t.episodes += 1
        stream = _new_stream(rng, env, t)
        for _ in range(n_steps):
            obs, reward, terminated, truncated, info = env.step(stream.next())
            t.steps += 1
            t.single_steps += 1
            _check_step(t, space, obs, reward, info, hp, nominal_hyd, terminated, stream.kind)
            if terminated or truncated:
                t.terminations[info["terminated_by"] or "truncated"] += 1
                obs, info = env.reset(seed=int(rng.integers(2**31)))
                _check_step(t, space, obs, 0.0, info, hp, nominal_hyd, True)
                t.episodes += 1
                stream = _new_stream(rng, env, t)
    finally:
        env.close()


def _run_vector(kw: dict[str, Any], n_substeps: int, rng: np.random.Generator, t: Tally, nominal_hyd: bool) -> None:
    from exo_env.vector import KneeExoVectorEnv

    venv = KneeExoVectorEnv(VECTOR_ENVS, n_threads=1, **kw)
    sub = venv.envs[0]
    hp, space = sub.hydraulics, sub.observation_space
    try:
        obs, _ = venv.reset(seed=int(rng.integers(2**31)))
        streams = [_new_stream(rng, sub, t) for _ in range(VECTOR_ENVS)]
        t.episodes += VECTOR_ENVS
        done_prev = np.zeros(VECTOR_ENVS, dtype=bool)
        for _ in range(max(1, n_substeps // VECTOR_ENVS)):
            actions = np.stack([s.next() for s in streams])
            obs, rewards, terminated, truncated, infos = venv.step(actions)
            t.steps += VECTOR_ENVS
            t.vector_substeps += VECTOR_ENVS
            for i in range(VECTOR_ENVS):
                if done_prev[i]:  # next-step autoreset: this row was reset, its reward is 0
                    _check_step(t, space, obs[i], float(rewards[i]), None, hp, nominal_hyd)
                    streams[i] = _new_stream(rng, sub, t)
                    t.episodes += 1
                    continue
                row_info = {"pressures": infos["pressures"][i], "piston_position": infos["piston_position"][i]}
                _check_step(
                    t, space, obs[i], float(rewards[i]), row_info, hp, nominal_hyd, bool(terminated[i]), streams[i].kind
                )
                if terminated[i] or truncated[i]:
                    t.terminations[str(infos["terminated_by"][i]) or "truncated"] += 1
            done_prev = terminated | truncated
    finally:
        venv.close()


def fuzz(
    n_steps: int,
    seed: int = 0,
    progress: Callable[[Tally, float], None] | None = None,
    steps_per_config: int = STEPS_PER_CONFIG,
    nominal: bool = False,
) -> Tally:
    """Run about ``n_steps`` environment steps (single-env steps plus vector sub-steps) over
    random configurations (``nominal``: the default one only); ``progress(tally, elapsed_s)`` is
    called after each configuration."""
    rng = np.random.default_rng(seed)
    t = Tally()
    t0 = time.perf_counter()
    nominal_hyd = HydraulicParams.load("default")
    while t.steps < n_steps:
        try:
            kw = random_config(rng, nominal)
        except ConfigError:  # a check across fields (e.g. the foot CM beyond the shank length)
            t.rejected_configs += 1
            continue
        budget = min(steps_per_config, n_steps - t.steps)
        vector = rng.random() < VECTOR_SHARE
        try:
            runner = _run_vector if vector else _run_single
            is_nominal = kw.get("hydraulics", nominal_hyd) == nominal_hyd and kw.get("pressure_rails", 2) == 2
            t.configs += 1
            runner(kw, budget, rng, t, is_nominal)
        except ConfigError:
            t.configs -= 1
            t.rejected_configs += 1
        except Exception as exc:  # noqa: BLE001 - counting every failure is the point
            t.exception("vector" if vector else "single", exc, kw)
            t.steps += 1  # never loop forever on a configuration that always fails
        if progress is not None:
            progress(t, time.perf_counter() - t0)
    return t


def _print_progress(t: Tally, elapsed: float, total: int) -> None:
    rate = t.steps / elapsed if elapsed > 0 else 0.0
    print(
        f"  {t.steps:>9d}/{total} steps  {t.configs} configs  {t.episodes} episodes  bad {t.bad}  "
        f"({rate:,.0f} steps/s, {elapsed:.0f} s)",
        file=sys.stderr,
        flush=True,
    )


def report(t: Tally) -> str:
    """The human-readable summary of a fuzz run."""
    lines = [
        f"steps {t.steps} (single-env {t.single_steps}, vector sub-steps {t.vector_substeps}), "
        f"{t.configs} configurations ({t.rejected_configs} drawn ones rejected by the constructor), "
        f"{t.episodes} episodes",
        f"non-finite observations {t.non_finite_obs}, rewards {t.non_finite_reward}, info values "
        f"{t.non_finite_info}; observations outside the space {t.out_of_space_obs}; exceptions {t.exceptions}",
        "terminations: " + ", ".join(f"{k} {v}" for k, v in sorted(t.terminations.items())),
        "action streams (episodes): " + ", ".join(f"{k} {v}" for k, v in sorted(t.streams.items())),
        f"chamber pressure: max {t.max_pressure_over_hp:.3f} x p_HP (shipped hydraulics: "
        f"{t.max_pressure_over_hp_nominal:.3f} x p_HP), min {t.min_pressure_over_lp:.3g} x p_LP",
        "max chamber pressure / p_HP by action stream: "
        + ", ".join(f"{k} {v:.3f}" for k, v in sorted(t.max_pressure_over_hp_by_stream.items())),
        f"piston position / stroke: {t.min_piston_over_stroke:.3f} .. {t.max_piston_over_stroke:.3f} "
        "(outside [0, 1] ends the episode: 'stroke'; extremes over steps that did not end an episode)",
        f"largest |reward| {t.max_abs_reward:.4g} (squared: {t.max_abs_reward**2:.4g}; finite for reward normalisers)",
    ]
    for e in t.exception_samples:
        lines.append(f"  exception in {e['where']}: {e['type']}: {e['message']}")
    lines.append(
        "OK: nothing non-finite, nothing outside the space, no exception"
        if t.bad == 0
        else f"FAILED: {t.bad} bad events"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m tools.fuzz --steps N [--seed S] [--json PATH] [--quiet]`` (or ``--bad-inputs``:
    :mod:`tools.bad_inputs`); exit status 1 on any bad event."""
    import argparse

    p = argparse.ArgumentParser(
        prog="python -m tools.fuzz",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n\n")[0],
        epilog="example: python -m tools.fuzz --steps 20000            (or: python -m tools.fuzz --bad-inputs)",
    )
    p.add_argument("--steps", type=int, default=100_000, help="environment steps in all (default 100000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps-per-config", type=int, default=STEPS_PER_CONFIG)
    p.add_argument("--nominal", action="store_true", help="the default configuration only (random seeds)")
    p.add_argument("--json", help="also write the tally to this JSON file")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument(
        "--bad-inputs",
        action="store_true",
        help="instead: try every class of bad input and print the table of the errors they get",
    )
    args = p.parse_args(argv)
    if args.bad_inputs:
        from tools.bad_inputs import main as bad_inputs_main

        return bad_inputs_main()
    if args.steps < 1 or args.steps_per_config < 1:
        raise ValueError("--steps and --steps-per-config must be >= 1")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    print(f"fuzzing KneeExo-v0: {args.steps} steps, seed {args.seed} ...", file=sys.stderr, flush=True)
    progress = None if args.quiet else (lambda t, s: _print_progress(t, s, args.steps))
    t0 = time.perf_counter()
    t = fuzz(
        args.steps, seed=args.seed, progress=progress, steps_per_config=args.steps_per_config, nominal=args.nominal
    )
    wall = time.perf_counter() - t0
    print(report(t))
    print(f"({wall:.0f} s)")
    if args.json:
        meta = {"seed": args.seed, "steps_requested": args.steps, "nominal": args.nominal, "wall_time_s": wall}
        Path(args.json).write_text(json.dumps({**t.to_dict(), **meta}, indent=2) + "\n")
    return 0 if t.bad == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
