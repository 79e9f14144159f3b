"""exo_env: the environments of a benchmark for the control of wearable robots, and their tools:
KneeExo-v0 (a digital-hydraulic knee exoskeleton) and MedSwing-v0 (a MED-actuated prosthetic swing)."""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"


def _set_numba_cache_dir() -> None:
    """Keep numba's compiled-kernel cache per version of this package's source.

    numba invalidates a cached function only when its own file changes, not when a function
    it calls (in another module) does; a cache directory keyed by a hash of all the package's
    sources can never serve stale machine code. A user's own NUMBA_CACHE_DIR is respected.
    """
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    digest = hashlib.sha1()
    for path in sorted(Path(__file__).resolve().parent.rglob("*.py")):
        digest.update(path.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "exo_env" / "numba"
    os.environ["NUMBA_CACHE_DIR"] = str(base / digest.hexdigest()[:16])


_set_numba_cache_dir()


def register_envs() -> None:
    """Register ``exo_env/KneeExo-v0`` and ``exo_env/MedSwing-v0`` with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    if "exo_env/KneeExo-v0" not in registry:
        register(
            id="exo_env/KneeExo-v0",
            entry_point="exo_env.env:KneeExoEnv",
            vector_entry_point="exo_env.vector:KneeExoVectorEnv",
            # no max_episode_steps: the environment truncates after its own n_cycles gait cycles,
            # and a step limit would cut long episodes (small dt, many cycles) silently
        )
    if "exo_env/MedSwing-v0" not in registry:
        register(id="exo_env/MedSwing-v0", entry_point="exo_env.med.env:MedSwingEnv")


def _register_when_gymnasium_loads() -> None:
    """Register now if Gymnasium is loaded, else right after its import (not before).

    Importing Gymnasium costs a fair part of a second, which tools that never make an
    environment (``exo gait list``, ``exo gait check``, reading configurations) need not pay.
    ``exo_env_autoregister`` adds the import hook that calls :func:`register_envs` once
    ``gymnasium`` has finished importing; so ``import exo_env`` followed, in any order, by
    ``import gymnasium`` finds the envs (as do ``gymnasium.register_envs(exo_env)`` and
    ``gymnasium.make("exo_env:exo_env/KneeExo-v0")``, which imports it).
    """
    if "gymnasium" in sys.modules:
        register_envs()
        return
    try:
        import exo_env_autoregister  # noqa: F401  (installs the hook once)
    except ImportError:  # the hook module is not importable here: register the eager way
        register_envs()


_register_when_gymnasium_loads()
