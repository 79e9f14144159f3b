"""The trained agents for the harness's controller registry (``exo_harness.registry``).

``ppo`` (:class:`agents.ppo_controller.PPOController`, knee-exo) is listed once a policy is shipped in
``agents/policies/ppo`` that can decide here: its exported arrays (numpy only, the base
install), or its policy.zip with torch installed to read the weights from. Nothing is imported
until it is built. ``ppo-gaits`` (:class:`agents.ppo_controller.PPOGaitsController`) is the same for the
policy trained on the gait library's train split, shipped in ``agents/policies/ppo-gaits``.
``dagger`` (:class:`agents.dagger.DaggerController`, knee-exo) is listed once its weights are
shipped in ``agents/policies/dagger`` (numpy only). ``rl`` (:class:`agents.med_policy.MedRLController`,
MedSwing-v0) is listed once its exported arrays are shipped in ``agents/policies/med-rl``.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from typing import Any

SHIPPED_POLICY = Path(__file__).resolve().parent / "policies" / "ppo" / "policy.json"
SHIPPED_WEIGHTS = SHIPPED_POLICY.with_name("policy_weights.npz")
# the policy trained on the gait library's train split (configs/ppo_gaits_pt_w5.yaml, then _polish.yaml)
GAITS_POLICY = SHIPPED_POLICY.parents[1] / "ppo-gaits" / "policy.json"
# the imitation of mpc-long with memory (agents/dagger.py, tools/dagger/train.py): numpy inference
DAGGER_WEIGHTS = SHIPPED_POLICY.parents[1] / "dagger" / "policy_weights.npz"
# the MedSwing-v0 agent (agents/med_policy.py): numpy inference from its exported arrays only
MED_RL_WEIGHTS = SHIPPED_POLICY.parents[1] / "med-rl" / "policy_weights.npz"
# the MedSwing-v0 imitation of nmpc-event-landing (tools/med_dagger/train.py): numpy inference
MED_DAGGER_WEIGHTS = SHIPPED_POLICY.parents[1] / "med-dagger" / "policy_weights.npz"


def ppo_available(policy: Path = SHIPPED_POLICY) -> bool:
    """A policy directory that can decide here: its exported arrays, or its zip and torch."""
    if not policy.is_file():
        return False
    if policy.with_name("policy_weights.npz").is_file():
        return True
    return policy.with_name("policy.zip").is_file() and importlib.util.find_spec("torch") is not None


def policy_provenance(policy_dir: Path) -> dict[str, Any] | None:
    """What a shipped policy was trained and selected on (its ``provenance.json``, written with
    the policy; docs/PROTOCOL.md), with the directory it decides from; None without the file."""
    path = policy_dir / "provenance.json"
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a readable provenance record ({exc})") from None
    if not isinstance(record, dict):
        raise ValueError(f"{path}: a provenance record must be a JSON object")
    return {**record, "policy_dir": str(policy_dir)}


def controller_entries() -> list[dict[str, Any]]:
    entries = []
    knee = {"envs": ("knee-exo",), "family": "learned"}
    if ppo_available():
        prov = policy_provenance(SHIPPED_POLICY.parent)
        entry = {"name": "ppo", "entry_point": "agents.ppo_controller:PPOController", **knee, "provenance": prov}
        entries.append(entry)
    if ppo_available(GAITS_POLICY):
        prov = policy_provenance(GAITS_POLICY.parent)
        entries.append(
            {"name": "ppo-gaits", "entry_point": "agents.ppo_controller:PPOGaitsController", **knee, "provenance": prov}
        )
    if DAGGER_WEIGHTS.is_file():
        prov = policy_provenance(DAGGER_WEIGHTS.parent)
        entries.append({"name": "dagger", "entry_point": "agents.dagger:DaggerController", **knee, "provenance": prov})
    if MED_RL_WEIGHTS.is_file():
        entries.append(
            {
                "name": "rl",
                "entry_point": "agents.med_policy:MedRLController",
                "envs": ("med-swing",),
                "family": "learned",
                "provenance": policy_provenance(MED_RL_WEIGHTS.parent),
            }
        )
    if MED_DAGGER_WEIGHTS.is_file():
        entries.append(
            {
                "name": "med-dagger",
                "entry_point": "agents.med_policy:MedDaggerController",
                "envs": ("med-swing",),
                "family": "learned",
                "provenance": policy_provenance(MED_DAGGER_WEIGHTS.parent),
            }
        )
    return entries


def trainer_entries() -> list[dict[str, Any]]:
    """The trainers of ``exo train`` (``exo_harness.trainers``): PPO on KneeExo-v0, SAC and PPO on
    MedSwing-v0, each with its configuration in ``configs/``."""
    from agents.manifest import SAFETY_NOTE

    med = {"entry_point": "agents.med_rl:run", "env": "med-swing", "note": "Runs start afresh (no --resume)."}
    return [
        {
            "name": "ppo",
            "entry_point": "agents.ppo:run",
            "env": "knee-exo",
            "default_config": "configs/ppo.yaml",
            "description": "PPO on KneeExo-v0 (agents/ppo.py): checkpoints, logs, the final policy",
            "note": SAFETY_NOTE,
            "resumable": True,
            "controllers": True,  # the expert of configs with demonstrations (mpc-long)
        },
        {
            **med,
            "name": "med-sac",
            "default_config": "configs/med_sac.yaml",
            "description": "SAC on MedSwing-v0 (agents/med_rl.py): the policy, progress.csv, the curve",
            "params": {"algorithm": "sac"},
        },
        {
            **med,
            "name": "med-ppo",
            "default_config": "configs/med_ppo.yaml",
            "description": "PPO on MedSwing-v0 (agents/med_rl.py): the policy, progress.csv, the curve",
            "params": {"algorithm": "ppo"},
        },
    ]
