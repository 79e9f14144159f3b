"""The ``demonstrations`` and ``bc`` sections of a PPO training configuration (learning from
demonstrations, ``configs/ppo_gaits_bc.yaml``): defaults and validation.

Every key is checked; an unknown key or a value of the wrong kind raises ``ValueError`` naming
the file, the section and the key.
"""

from __future__ import annotations

from typing import Any

from agents.config_checks import check_int, check_number, check_section

DEMONSTRATIONS_DEFAULTS: dict[str, Any] = {
    "expert": "mpc-long",  # a registered KneeExo-v0 controller, built by the trainer's factory
    "expert_params": {},  # its keyword parameters
    "n_envs": 16,  # sub-environments collecting at once
    "steps_per_env": 8000,  # control periods per sub-environment with the expert in control
    "perturb_probability": 0.1,  # DART: share of steps executing a perturbed level
    "perturb_span": 2,  # ... at most this many force levels from the expert's
    "dagger_iterations": 2,  # rounds with the clone in control and the expert labelling
    "dagger_steps_per_env": 4000,  # control periods per sub-environment in each round
    "seed_offset": 1000,  # demonstration episodes use seeds from seed + seed_offset (not PPO's)
}
BC_DEFAULTS: dict[str, Any] = {
    "epochs": 30,  # passes over the demonstrations (first cloning; each DAgger round again)
    "batch_size": 1024,
    "learning_rate": 1e-3,  # Adam, actor only
    "validation_fraction": 0.1,  # held-out share of the samples (reported, not used to stop)
    "value_pretrain_steps": 100_000,  # PPO steps at the start of fine-tuning with the actor frozen
}


def parse_demonstrations(path: str, raw: Any) -> dict[str, Any]:
    """The validated ``demonstrations`` section (defaults filled in)."""
    where = f"{path}: demonstrations"
    d = {**DEMONSTRATIONS_DEFAULTS, **check_section(where, raw, set(DEMONSTRATIONS_DEFAULTS))}
    if not isinstance(d["expert"], str) or not d["expert"]:
        raise ValueError(f"{where}.expert must be a controller name, got {d['expert']!r}")
    # the name is resolved by the factory the trainer is given (agents.ppo.train's
    # make_controller: the harness's registry under exo train), before anything is built
    if not isinstance(d["expert_params"], dict):
        raise ValueError(f"{where}.expert_params must be a mapping, got {d['expert_params']!r}")
    d["expert_params"] = dict(d["expert_params"])
    for key, lo in (
        ("n_envs", 1),
        ("steps_per_env", 1),
        ("perturb_span", 1),
        ("dagger_iterations", 0),
        ("dagger_steps_per_env", 1),
        ("seed_offset", 0),
    ):
        d[key] = check_int(f"{where}.{key}", d[key], lo)
    d["perturb_probability"] = check_number(f"{where}.perturb_probability", d["perturb_probability"], 0.0, 1.0)
    return d


def parse_bc(path: str, raw: Any) -> dict[str, Any]:
    """The validated ``bc`` section (defaults filled in)."""
    where = f"{path}: bc"
    b = {**BC_DEFAULTS, **check_section(where, raw, set(BC_DEFAULTS))}
    b["epochs"] = check_int(f"{where}.epochs", b["epochs"], 1)
    b["batch_size"] = check_int(f"{where}.batch_size", b["batch_size"], 1)
    b["value_pretrain_steps"] = check_int(f"{where}.value_pretrain_steps", b["value_pretrain_steps"], 0)
    b["learning_rate"] = check_number(f"{where}.learning_rate", b["learning_rate"], 0.0, 1.0, lo_open=True)
    b["validation_fraction"] = check_number(
        f"{where}.validation_fraction", b["validation_fraction"], 0.0, 1.0, hi_open=True
    )
    return b
