"""The trained agents for the harness's controller registry (``exo_harness.registry``).

``ppo`` (:class:`agents.ppo.PPOController`, knee-exo) is listed once a policy is shipped in
``agents/policies/ppo`` that can decide here: its exported arrays (numpy only, the base
install), or its policy.zip with torch installed to read the weights from. Nothing is imported
until it is built. ``ppo-gaits`` (:class:`agents.ppo.PPOGaitsController`) is the same for the
policy trained on the gait library's train split, shipped in ``agents/policies/ppo-gaits``.
``rl`` (:class:`agents.med_policy.MedRLController`, MedSwing-v0) is listed once its exported
arrays are shipped in ``agents/policies/med-rl``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

SHIPPED_POLICY = Path(__file__).resolve().parent / "policies" / "ppo" / "policy.json"
SHIPPED_WEIGHTS = SHIPPED_POLICY.with_name("policy_weights.npz")
# the policy trained on the gait library's train split (configs/ppo_gaits_pt_w5.yaml, then _polish.yaml)
GAITS_POLICY = SHIPPED_POLICY.parents[1] / "ppo-gaits" / "policy.json"
# the MedSwing-v0 agent (agents/med_policy.py): numpy inference from its exported arrays only
MED_RL_WEIGHTS = SHIPPED_POLICY.parents[1] / "med-rl" / "policy_weights.npz"


def ppo_available(policy: Path = SHIPPED_POLICY) -> bool:
    """A policy directory that can decide here: its exported arrays, or its zip and torch."""
    if not policy.is_file():
        return False
    if policy.with_name("policy_weights.npz").is_file():
        return True
    return policy.with_name("policy.zip").is_file() and importlib.util.find_spec("torch") is not None


def controller_entries() -> list[dict[str, Any]]:
    entries = []
    if ppo_available():
        entries.append({"name": "ppo", "entry_point": "agents.ppo:PPOController", "envs": ("knee-exo",)})
    if ppo_available(GAITS_POLICY):
        entries.append({"name": "ppo-gaits", "entry_point": "agents.ppo:PPOGaitsController", "envs": ("knee-exo",)})
    if MED_RL_WEIGHTS.is_file():
        entries.append({"name": "rl", "entry_point": "agents.med_policy:MedRLController", "envs": ("med-swing",)})
    return entries
