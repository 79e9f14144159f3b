"""The configuration of a DAgger run (``configs/dagger.yaml``), read and checked before any work."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

EVALUATION_SEED_FLOOR = 1000  # seeds from here on are the protocol's (docs/PROTOCOL.md): never used here


@dataclasses.dataclass(frozen=True)
class DaggerConfig:
    """A run's settings (units and meaning in ``configs/dagger.yaml``)."""

    seed: int = 0
    torch_threads: int = 1
    expert: str = "mpc-long"
    expert_params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    env: Mapping[str, Any] = dataclasses.field(default_factory=lambda: {"preview_steps": 10, "preview_torque": True})
    walkers: str = "train"
    walker_names: tuple[str, ...] = ()  # a subset of the split (empty: all of it)
    scenarios: Mapping[str, int] = dataclasses.field(default_factory=lambda: {"nominal": 1})
    env_seed_base: int = 0
    round0_episodes: int = 360
    perturb_probability: float = 0.15
    perturb_span: int = 2
    dagger_rounds: int = 8
    dagger_episodes: int = 240
    net_arch: tuple[int, ...] = (256, 256)
    memory_lags: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
    filter_time_constants: tuple[float, ...] = ()  # the signals' low-passes [control periods]; none
    actuator_signal: bool = False  # the sixth signal F_level · dz1/dψ (agents.dagger.ACTUATOR_SIGNAL)
    # an experiment: mpc-long's own estimate appended to the features (tools/dagger/expert_state.py)
    expert_state: bool = False
    # the policy's own nominal-model estimate appended (agents.dagger.NOMINAL_ESTIMATE_NAMES)
    nominal_estimate: bool = False
    # the learned tracking-error estimator (agents.tracking_estimator), fitted on round 0's data
    # to the true error: its GRU's hidden size (0: none), epochs, Adam's rate, episodes per batch
    estimator_hidden: int = 0
    estimator_epochs: int = 100
    estimator_learning_rate: float = 3e-3
    estimator_batch_episodes: int = 32
    epochs: int = 12
    batch_size: int = 512
    learning_rate: float = 1e-3
    # λ of the switch term: on samples where the expert kept the previous applied level, λ × the
    # probability the policy puts on any other level is added to the cross-entropy (0: none)
    switch_penalty: float = 0.0
    # β: the switch term's weight is 1 + β on samples whose previous level was taken one period
    # before (the learner's excess switches are returns within a period or two), 1 elsewhere
    switch_fresh_weight: float = 0.0
    val_walkers: str = "validation"
    val_walker_names: tuple[str, ...] = ()
    val_scenarios: tuple[str, ...] = ("nominal",)
    val_seeds: tuple[int, ...] = (100, 101, 102)
    val_hysteresis: tuple[float, ...] = (0.0, 0.5, 1.0, 2.0)
    tie_tolerance: float = 0.01
    # the rule's penalties: the score plus switch_penalty × max(0, Δn_F,sw − switch_allowance) and
    # energy_penalty × max(0, ΔE_in − energy_allowance [J]), Δ the candidate's mean over the
    # scenarios minus the expert's (0: the plain score)
    val_switch_penalty: float = 0.0
    val_switch_allowance: float = 0.0
    val_energy_penalty: float = 0.0
    val_energy_allowance: float = 0.0

    @property
    def n_rounds(self) -> int:
        """Round 0 (expert in control) and the DAgger rounds."""
        return 1 + self.dagger_rounds

    def episodes(self, round_: int) -> int:
        return self.round0_episodes if round_ == 0 else self.dagger_episodes

    def as_yaml(self) -> str:
        return yaml.safe_dump(to_mapping(self), sort_keys=False)


# YAML section -> {key: field}
_SECTIONS: dict[str, dict[str, str]] = {
    "": {
        "seed": "seed",
        "torch_threads": "torch_threads",
        "expert": "expert",
        "expert_params": "expert_params",
        "env": "env",
        "walkers": "walkers",
        "walker_names": "walker_names",
        "scenarios": "scenarios",
        "env_seed_base": "env_seed_base",
    },
    "round0": {
        "episodes": "round0_episodes",
        "perturb_probability": "perturb_probability",
        "perturb_span": "perturb_span",
    },
    "dagger": {"rounds": "dagger_rounds", "episodes": "dagger_episodes"},
    "policy": {
        "net_arch": "net_arch",
        "memory_lags": "memory_lags",
        "filter_time_constants": "filter_time_constants",
        "actuator_signal": "actuator_signal",
        "expert_state": "expert_state",
        "nominal_estimate": "nominal_estimate",
    },
    "training": {
        "epochs": "epochs",
        "batch_size": "batch_size",
        "learning_rate": "learning_rate",
        "switch_penalty": "switch_penalty",
        "switch_fresh_weight": "switch_fresh_weight",
    },
    "estimator": {
        "hidden": "estimator_hidden",
        "epochs": "estimator_epochs",
        "learning_rate": "estimator_learning_rate",
        "batch_episodes": "estimator_batch_episodes",
    },
    "validation": {
        "walkers": "val_walkers",
        "walker_names": "val_walker_names",
        "scenarios": "val_scenarios",
        "seeds": "val_seeds",
        "hysteresis": "val_hysteresis",
        "tie_tolerance": "tie_tolerance",
        "switch_penalty": "val_switch_penalty",
        "switch_allowance": "val_switch_allowance",
        "energy_penalty": "val_energy_penalty",
        "energy_allowance": "val_energy_allowance",
    },
}


def to_mapping(cfg: DaggerConfig) -> dict[str, Any]:
    """The configuration as the YAML layout (sections), plain types."""
    out: dict[str, Any] = {}
    for section, keys in _SECTIONS.items():
        target = out if not section else out.setdefault(section, {})
        for key, field in keys.items():
            v = getattr(cfg, field)
            target[key] = list(v) if isinstance(v, tuple) else (dict(v) if isinstance(v, Mapping) else v)
    return out


def from_mapping(data: Mapping[str, Any], where: str = "config") -> DaggerConfig:
    """A checked :class:`DaggerConfig` from the YAML layout; ValueError naming the key."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: expected a mapping at the top level")
    values: dict[str, Any] = {}
    sections = {k for k in _SECTIONS if k}
    for key, value in data.items():
        if key in sections:
            if not isinstance(value, Mapping):
                raise ValueError(f"{where}: section '{key}' must be a mapping")
            for sub, v in value.items():
                if sub not in _SECTIONS[key]:
                    raise ValueError(f"{where}: unknown key '{key}.{sub}' (known: {', '.join(_SECTIONS[key])})")
                values[_SECTIONS[key][sub]] = v
        elif key in _SECTIONS[""]:
            values[_SECTIONS[""][key]] = value
        else:
            raise ValueError(f"{where}: unknown key '{key}'")
    for name in ("walker_names", "net_arch", "memory_lags", "val_walker_names", "val_scenarios", "val_seeds"):
        if name in values:
            values[name] = tuple(values[name])
    for name in ("val_hysteresis", "filter_time_constants"):
        if name in values:
            values[name] = tuple(float(h) for h in values[name])
    cfg = DaggerConfig(**values)
    check(cfg, where)
    return cfg


def load_config(path: str | Path) -> DaggerConfig:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"{path}: cannot read the configuration ({exc})") from None
    return from_mapping(data or {}, str(path))


def _positive_int(where: str, name: str, v: Any, low: int = 1) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or v < low:
        raise ValueError(f"{where}: {name} must be an integer >= {low}, got {v!r}")


def check(cfg: DaggerConfig, where: str = "config") -> None:
    """ValueError naming the first setting out of range (seeds, counts, rates, scenarios)."""
    from exo_harness.knee_exo import SCENARIOS

    for name in ("torch_threads", "round0_episodes", "perturb_span", "epochs", "batch_size"):
        _positive_int(where, name, getattr(cfg, name))
    _positive_int(where, "dagger_rounds", cfg.dagger_rounds, 0)
    _positive_int(where, "dagger_episodes", cfg.dagger_episodes, 1 if cfg.dagger_rounds else 0)
    _positive_int(where, "seed", cfg.seed, 0)
    _positive_int(where, "env_seed_base", cfg.env_seed_base, 0)
    if not 0.0 <= float(cfg.perturb_probability) <= 1.0:
        raise ValueError(f"{where}: round0.perturb_probability must lie in [0, 1], got {cfg.perturb_probability!r}")
    if not 0.0 < float(cfg.learning_rate) < 1.0:
        raise ValueError(f"{where}: training.learning_rate must lie in (0, 1), got {cfg.learning_rate!r}")
    if not cfg.net_arch or any(isinstance(k, bool) or not isinstance(k, int) or k < 1 for k in cfg.net_arch):
        raise ValueError(f"{where}: policy.net_arch must be a list of layer widths >= 1, got {list(cfg.net_arch)}")
    if not cfg.scenarios or not isinstance(cfg.scenarios, Mapping):
        raise ValueError(f"{where}: scenarios must map scenario names to environments per walker")
    for name, n in {**cfg.scenarios, **dict.fromkeys(cfg.val_scenarios, 1)}.items():
        if name not in SCENARIOS:
            raise ValueError(f"{where}: unknown scenario {name!r} (known: {', '.join(SCENARIOS)})")
        _positive_int(where, f"scenarios.{name}", n)
    if not cfg.val_seeds or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in cfg.val_seeds):
        raise ValueError(f"{where}: validation.seeds must be integers >= 0, got {list(cfg.val_seeds)}")
    if max(cfg.val_seeds) >= EVALUATION_SEED_FLOOR or last_env_seed(cfg) >= EVALUATION_SEED_FLOOR:
        raise ValueError(
            f"{where}: seeds must stay below {EVALUATION_SEED_FLOOR} (the evaluation seeds are the protocol's); "
            f"training would use {cfg.env_seed_base}-{last_env_seed(cfg)}, validation {list(cfg.val_seeds)}"
        )
    if not cfg.val_hysteresis or any(not h >= 0.0 for h in cfg.val_hysteresis):
        raise ValueError(f"{where}: validation.hysteresis must be numbers >= 0 [logits]")
    if not 0.0 <= float(cfg.tie_tolerance) < 1.0:
        raise ValueError(f"{where}: validation.tie_tolerance must lie in [0, 1), got {cfg.tie_tolerance!r}")
    for name in (
        "switch_penalty",
        "switch_fresh_weight",
        "val_switch_penalty",
        "val_switch_allowance",
        "val_energy_penalty",
    ):
        v = getattr(cfg, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0.0:
            raise ValueError(f"{where}: {name} must be a number >= 0, got {v!r}")
    if isinstance(cfg.val_energy_allowance, bool) or not isinstance(cfg.val_energy_allowance, (int, float)):
        raise ValueError(f"{where}: validation.energy_allowance must be a number [J]")
    if any(not t > 0.0 for t in cfg.filter_time_constants) or len(set(cfg.filter_time_constants)) != len(
        cfg.filter_time_constants
    ):
        raise ValueError(f"{where}: policy.filter_time_constants must be distinct numbers > 0 [control periods]")
    _positive_int(where, "estimator.hidden", cfg.estimator_hidden, 0)
    _positive_int(where, "estimator.epochs", cfg.estimator_epochs)
    _positive_int(where, "estimator.batch_episodes", cfg.estimator_batch_episodes)
    if not 0.0 < float(cfg.estimator_learning_rate) < 1.0:
        raise ValueError(f"{where}: estimator.learning_rate must lie in (0, 1), got {cfg.estimator_learning_rate!r}")
    if cfg.estimator_hidden and not cfg.actuator_signal:
        raise ValueError(f"{where}: the estimator reads the actuator torque: set policy.actuator_signal: true")
    if not isinstance(cfg.expert_state, bool):
        raise ValueError(f"{where}: policy.expert_state must be true or false, got {cfg.expert_state!r}")
    if not isinstance(cfg.nominal_estimate, bool):
        raise ValueError(f"{where}: policy.nominal_estimate must be true or false, got {cfg.nominal_estimate!r}")
    if sum((cfg.expert_state, cfg.nominal_estimate, bool(cfg.estimator_hidden))) > 1:
        raise ValueError(
            f"{where}: policy.expert_state, policy.nominal_estimate and a learned estimator: choose one of them"
        )
    if not isinstance(cfg.actuator_signal, bool):
        raise ValueError(f"{where}: policy.actuator_signal must be true or false, got {cfg.actuator_signal!r}")
    if cfg.walkers not in ("train",):
        raise ValueError(f"{where}: walkers must be 'train' (training data come from the train walkers only)")
    if cfg.val_walkers not in ("train", "validation"):
        raise ValueError(f"{where}: validation.walkers must be 'train' or 'validation', never the test walkers")


def n_slots(cfg: DaggerConfig) -> int:
    """Training environments: one per walker and scenario instance."""
    from exo_env.gait.library import gaits_in_split

    walkers = cfg.walker_names or tuple(gaits_in_split(cfg.walkers))
    return len(walkers) * sum(int(n) for n in cfg.scenarios.values())


def last_env_seed(cfg: DaggerConfig) -> int:
    """The largest environment seed training uses (each round reseeds every environment once)."""
    return cfg.env_seed_base + cfg.n_rounds * n_slots(cfg) - 1
