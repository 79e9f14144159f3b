"""Episodes on the train walkers, the expert labelling every step (DAgger's data).

One *slot* per train walker and scenario instance: a ``KneeExoEnv`` built as the harness builds
that scenario on that walker (its leg and contact model, the policy's preview), its own expert
(``mpc-long``, reset on the episode's description as the harness resets it) and the learner's
:class:`agents.dagger.FeatureBuilder`. A round's episodes cycle over the slots; each slot's
environment is seeded once per round (``seed = env_seed_base + round · n_slots + slot``), its
later episodes continue its random stream, so a round is reproducible on its own (``--resume``).

Per step the record holds the raw observation, the episode's noise features, the expert's
level (the label) and the level applied: the expert's own with DART perturbations (round 0:
Laskey et al. 2017), or the learner's greedy decision (DAgger rounds: Ross et al. 2011). The
expert is told a level applied instead of its own (``tell_applied_level``), so its filter
follows what the valves did.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from agents.dagger import FeatureBuilder, hysteresis_choice, nominal_estimate_features
from agents.demonstrations import tell_applied_level
from agents.tracking_estimator import GruEstimator
from exo_env.env import KneeExoEnv
from exo_env.gait.library import gaits_in_split
from exo_env.plant.hydraulics import command_codes, level_code_table
from exo_env.plant.nominal_estimator import NominalEstimator
from exo_harness.harness import make_controller
from exo_harness.knee_exo import SCENARIOS
from tools.dagger.config import DaggerConfig, n_slots
from tools.dagger.expert_state import expert_state

# the learner in control: its raw features of one step (n_features,) -> the force levels' logits
Learner = Callable[[np.ndarray], np.ndarray]


@dataclasses.dataclass
class Slot:
    walker: str
    scenario: str
    env: KneeExoEnv
    expert: Any
    builder: FeatureBuilder
    nominal: NominalEstimator | None = None  # the policy's own estimator (policy.nominal_estimate)


@dataclasses.dataclass
class RoundData:
    """One round's steps: ``obs`` (n, n_obs) float32 as observed, ``noise`` (n, 3) the episode's
    noise features, ``labels`` / ``applied`` (n,) force levels, ``starts`` (n,) True at an
    episode's first step; counts and times of the collection."""

    obs: np.ndarray
    noise: np.ndarray
    labels: np.ndarray
    applied: np.ndarray
    starts: np.ndarray
    n_episodes: int = 0
    n_terminated: int = 0
    wall_s: float = 0.0
    features: np.ndarray | None = None  # the learner's features of each step, as built while collecting
    # (n, 2) the simulator's true tracking error (e [rad], ė [rad/s]) at each observation: a
    # training target of the learned estimator only, never a feature (None: not recorded)
    true_state: np.ndarray | None = None
    # (n, 3) the estimate appended to the features at each step: the policy's own nominal-model
    # estimate (policy.nominal_estimate) or the expert's (policy.expert_state, an experiment;
    # tools/dagger/expert_state.py); None: neither
    estimates: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.labels)

    def arrays(self) -> dict[str, np.ndarray]:
        keys = ("obs", "noise", "labels", "applied", "starts")
        keys += ("true_state",) if self.true_state is not None else ()
        keys += ("estimates",) if self.estimates is not None else ()
        return {k: getattr(self, k) for k in keys}

    @property
    def agreement(self) -> float:
        """Share of steps whose applied level was the expert's."""
        return float(np.mean(self.applied == self.labels)) if len(self) else 0.0


def walkers_of(split: str, names: Sequence[str], option: str) -> list[str]:
    """The walkers of ``split``, or the ``names`` of a subset of it (``option``: the
    configuration key, named in the error)."""
    members = gaits_in_split(split)
    chosen = list(names) or members
    outside = [w for w in chosen if w not in members]
    if outside:
        raise ValueError(f"{option} {outside} are not in the {split!r} split")
    return chosen


def train_walkers(cfg: DaggerConfig) -> list[str]:
    """The walkers the data come from: the train split, or the named subset of it."""
    return walkers_of(cfg.walkers, cfg.walker_names, "walker_names")


def env_kwargs(cfg: DaggerConfig, walker: str, scenario: str) -> dict[str, Any]:
    """The environment of a scenario on a walker, as the harness builds it, with the policy's preview."""
    return {"gait": walker, **SCENARIOS[scenario].env_kwargs(), **dict(cfg.env)}


def feature_builder(cfg: DaggerConfig, description: Any, estimator: GruEstimator | None = None) -> FeatureBuilder:
    """The policy's feature builder for an environment of ``description`` (its nominal levels),
    with the learned ``estimator`` (None: without)."""
    d = description
    forces = d.force_levels.forces_n if cfg.actuator_signal else None
    return FeatureBuilder(
        d.observation_names,
        d.force_levels.commands,
        d.n_rails,
        cfg.memory_lags,
        cfg.filter_time_constants,
        forces,
        estimator,
    )


def make_slots(cfg: DaggerConfig, progress: Callable[[str], None] = print) -> list[Slot]:
    """Every (train walker, scenario instance) with its environment, expert and feature builder."""
    slots = []
    for walker in train_walkers(cfg):
        for scenario, count in cfg.scenarios.items():
            for _ in range(int(count)):
                env = KneeExoEnv(**env_kwargs(cfg, walker, scenario))
                d = env.describe()
                builder = feature_builder(cfg, d)
                expert = make_controller(cfg.expert, **dict(cfg.expert_params))
                nominal = NominalEstimator() if cfg.nominal_estimate else None
                slots.append(Slot(walker, scenario, env, expert, builder, nominal))
    assert len(slots) == n_slots(cfg)
    progress(f"  {len(slots)} training environments: {len(train_walkers(cfg))} train walkers × {dict(cfg.scenarios)}")
    return slots


def dart(labels_rng: np.random.Generator, label: int, probability: float, span: int, n_levels: int) -> int:
    """DART: ``label``, or with ``probability`` another level at most ``span`` levels away (uniform)."""
    if labels_rng.random() >= probability:
        return label
    others = [k for k in range(max(0, label - span), min(n_levels - 1, label + span) + 1) if k != label]
    return int(others[labels_rng.integers(len(others))])


def collect_round(
    cfg: DaggerConfig,
    slots: Sequence[Slot],
    round_: int,
    learner: Learner | None,
    progress: Callable[[str], None] = print,
) -> RoundData:
    """The episodes of round ``round_``: the expert in control with DART when ``learner`` is
    None, else the learner (greedy, no hysteresis) with the expert labelling."""
    t0 = time.perf_counter()
    n_episodes = cfg.episodes(round_)
    rng = np.random.default_rng([cfg.seed, round_])
    commands = slots[0].env.describe().force_levels.commands
    n_rails = slots[0].env.hydraulics.n_rails
    level_of_code = level_code_table(commands, n_rails)
    n_levels = len(commands)
    obs_rows: list[np.ndarray] = []
    noise_rows: list[np.ndarray] = []
    feature_rows: list[np.ndarray] = []
    labels: list[int] = []
    applied: list[int] = []
    starts: list[bool] = []
    truth: list[tuple[float, float]] = []
    estimates: list[np.ndarray] = []
    terminated = 0
    seeded: set[int] = set()
    report = max(1, n_episodes // 4)
    for e in range(n_episodes):
        i = e % len(slots)
        s = slots[i]
        seed = None if i in seeded else cfg.env_seed_base + round_ * len(slots) + i
        seeded.add(i)
        obs, info = s.env.reset(seed=seed)
        d = s.env.describe()
        s.expert.reset(seed, d)
        s.builder.reset(d.noise)
        if s.nominal is not None:
            s.nominal.reset(d)
        noise = np.array([d.noise.angle_std_rad, d.noise.rate_std_rad_s, d.noise.torque_std_nm])
        first = True
        while True:
            f = s.builder.features(obs)  # the learner's memory follows every episode, whoever controls
            if s.nominal is not None:  # the policy's own estimate, as the controller builds it
                estimates.append(nominal_estimate_features(s.nominal, obs))
                f = np.concatenate([f, estimates[-1]])
            label = int(level_of_code[command_codes(s.expert.act(obs.copy())[None, :], n_rails)[0]])
            if cfg.expert_state:  # its estimate at this decision, as the experiment's controller reads it
                estimates.append(expert_state(s.expert))
                f = np.concatenate([f, estimates[-1]])
            if learner is None:
                act = dart(rng, label, cfg.perturb_probability, cfg.perturb_span, n_levels)
            else:
                act = hysteresis_choice(learner(f), -1, 0.0)
            if act != label:
                tell_applied_level(s.expert, act)
            obs_rows.append(obs)
            feature_rows.append(f)
            noise_rows.append(noise)
            labels.append(label)
            applied.append(act)
            starts.append(first)
            truth.append((info["shank_angle"] - info["shank_angle_ref"], info["shank_rate"] - info["shank_rate_ref"]))
            first = False
            obs, _, term, trunc, info = s.env.step(commands[act])
            if term or trunc:
                terminated += bool(info.get("terminated_by"))
                break
        if (e + 1) % report == 0 or e + 1 == n_episodes:
            progress(
                f"  round {round_}: {e + 1}/{n_episodes} episodes, {len(labels)} samples, "
                f"{np.mean(np.array(applied) == np.array(labels)):.1%} applied = expert, "
                f"{terminated} ended early ({time.perf_counter() - t0:.0f} s)"
            )
    return RoundData(
        np.asarray(obs_rows, dtype=np.float32),
        np.asarray(noise_rows, dtype=np.float64),
        np.asarray(labels, dtype=np.int64),
        np.asarray(applied, dtype=np.int64),
        np.asarray(starts, dtype=bool),
        n_episodes,
        terminated,
        time.perf_counter() - t0,
        np.asarray(feature_rows, dtype=np.float32),
        np.asarray(truth, dtype=np.float64),
        np.asarray(estimates, dtype=np.float64) if (cfg.expert_state or cfg.nominal_estimate) else None,
    )


def features_of(data: RoundData, builder: FeatureBuilder) -> np.ndarray:
    """The learner's features of every recorded step (float32), rebuilt episode by episode from
    the observations as the controller builds them at run time."""
    from types import SimpleNamespace

    n_extra = 0 if data.estimates is None else data.estimates.shape[1]
    out = np.empty((len(data), builder.n_features + n_extra), dtype=np.float32)
    for k in range(len(data)):
        if data.starts[k]:
            a, r, t = data.noise[k]
            builder.reset(SimpleNamespace(angle_std_rad=a, rate_std_rad_s=r, torque_std_nm=t))
        out[k, : builder.n_features] = builder.features(data.obs[k])
    if data.estimates is not None:
        out[:, builder.n_features :] = data.estimates
    return out
