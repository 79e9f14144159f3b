"""exo_env: a simulation benchmark for the control of a digital-hydraulic knee exoskeleton."""

from __future__ import annotations

__version__ = "0.1.0"

# A safety net above any sensible episode (50 s at the default 10 ms); the environment itself
# truncates after its ``n_cycles`` gait cycles.
MAX_EPISODE_STEPS = 5000


def register_envs() -> None:
    """Register ``exo_env/KneeExo-v0`` (called by Gymnasium through the entry point)."""
    from gymnasium.envs.registration import register, registry

    if "exo_env/KneeExo-v0" not in registry:
        register(
            id="exo_env/KneeExo-v0",
            entry_point="exo_env.env:KneeExoEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
        )



register_envs()
