"""Demonstrations for behaviour cloning: the expert ``mpc-long`` labelling the policy's observations.

The expert is built as the benchmark harness builds a controller: ``make_controller(name)`` and,
per episode, ``reset(seed, env.describe())``. In a randomised training episode the description
names the episode's walker (its recorded gait at the recorded cadence, its nominal leg and
contact model), the episode's sensor noise and whether the torque sensor is fitted; it does not
carry the cadence scaling, the mass and friction spread or the phase offset the plant was given
(those the expert, like the policy, meets only through its measurements). The expert never reads
the simulator's state.

Each control period the collector records

* the observation of the sub-environment, unnormalised, exactly the vector PPO receives from
  ``KneeExoVecEnv`` (its ``VecNormalize`` is applied later, by the learner);
* the expert's decision as a ``force-levels`` action index (the level whose valve command it
  returned, :func:`command_to_level`);

and executes a *behaviour* action that may differ from the label, so that the data cover the
states the learner will visit:

* DART (Laskey et al. 2017): with probability ``perturb_probability`` a level within
  ``perturb_span`` force levels of the expert's (never the expert's own) instead;
* DAgger (Ross et al. 2011): an action drawn from the learner's policy (``behaviour`` callable).

The expert's memory must follow the command actually applied. ``mpc-long`` reads the previous
valve command from the observation (``valve_a`` … ``valve_d``), but its Kalman filter predicts
the coming period with the force of the level *it* chose; :func:`tell_applied_level` sets that
force to the applied level's (a no-op when the expert's own choice was applied).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any

import numpy as np

# a behaviour policy: (raw observations (n, n_obs), the expert's levels (n,), rng) -> executed levels (n,)
Behaviour = Callable[[np.ndarray, np.ndarray, np.random.Generator], np.ndarray]


# ------------------------------------------------------------------------------ action mapping
def _rail_indices(commands: np.ndarray, n_rails: int) -> np.ndarray:
    """``commands`` as an (n, 4) int64 array of rail indices in [0, n_rails - 1], else ValueError."""
    c = np.asarray(commands, dtype=np.int64)
    if c.ndim != 2 or c.shape[1] != 4:
        raise ValueError(f"valve commands must be an (n, 4) array of rail indices, got shape {c.shape}")
    if c.min() < 0 or c.max() >= n_rails:
        raise ValueError(f"valve commands must hold rail indices in [0, {n_rails - 1}]")
    return c


class LevelMap:
    """``force-levels`` action index <-> valve command for one force-level table
    (``commands``: (n_levels, 4), sorted by force, the order ``VecForceLevelActions`` uses)."""

    def __init__(self, commands: np.ndarray, n_rails: int) -> None:
        from exo_env.plant.hydraulics import level_code_table

        self.n_rails = int(n_rails)
        self.commands = _rail_indices(commands, self.n_rails).copy()
        self._level_of_code = level_code_table(self.commands, self.n_rails)  # -1: not a level
        if np.count_nonzero(self._level_of_code >= 0) != len(self.commands):
            raise ValueError("force-level commands are not distinct")

    @property
    def n_levels(self) -> int:
        return len(self.commands)

    def level(self, command: np.ndarray) -> int:
        """The action index of valve command ``command`` (4 rail indices); ValueError if it is
        none of the force levels (with 3 rails, commands of equal force share one level)."""
        from exo_env.plant.hydraulics import command_codes

        code = command_codes(_rail_indices(np.reshape(command, (1, 4)), self.n_rails), self.n_rails)[0]
        level = int(self._level_of_code[code])
        if level < 0:
            raise ValueError(f"valve command {np.asarray(command).tolist()} is not one of the force levels")
        return level

    def command(self, level: int) -> np.ndarray:
        """The valve command of action index ``level``."""
        return self.commands[int(level)].copy()


def tell_applied_level(expert: Any, level: int) -> None:
    """Tell ``mpc-long`` (``MPCLongController``) that force level ``level`` (its own level
    numbering, the description's force-level order) was applied in the period that its last
    decision started, instead of the level it chose: its filter's next prediction then uses
    that level's force over the period (the previous valve command it reads from the next
    observation). Other controllers need nothing (no-op)."""
    set_applied = getattr(expert, "set_applied_level", None)
    if set_applied is not None:
        set_applied(int(level))


# ------------------------------------------------------------------------------ expert pool
class ExpertPool:
    """Expert controllers for many sub-environments, reused per walker: building ``mpc-long``'s
    preview tables takes ~0.1 s per walker, so a controller whose episode ended is kept and
    reset for the next episode on the same walker (``reset`` rebuilds nothing then)."""

    def __init__(self, make_expert: Callable[[], Any]) -> None:
        self._make = make_expert
        self._free: dict[tuple, list[Any]] = {}
        self._key_of: dict[int, tuple] = {}  # id(controller) -> the walker key it was reset for
        self.built = 0

    @staticmethod
    def _key(d: Any) -> tuple:
        return (id(d.gait), id(d.leg), id(d.contact), d.grf, id(d.transmission), id(d.hydraulics), d.dt)

    def acquire(self, seed: int, description: Any) -> Any:
        """A controller reset for an episode described by ``description``."""
        free = self._free.setdefault(self._key(description), [])
        if free:
            c = free.pop()
        else:
            c = self._make()
            self.built += 1
        c.reset(seed, description)
        self._key_of[id(c)] = self._key(description)
        return c

    def release(self, controller: Any) -> None:
        self._free.setdefault(self._key_of[id(controller)], []).append(controller)


# ------------------------------------------------------------------------------ collection
@dataclasses.dataclass
class Demonstrations:
    """Labelled observations: ``obs`` (n, n_obs) float32 as the environment gave them,
    ``labels`` (n,) the expert's force-level index, ``executed`` (n,) the level applied,
    ``episode_starts`` (n,) True at the first step of an episode."""

    obs: np.ndarray
    labels: np.ndarray
    executed: np.ndarray
    episode_starts: np.ndarray
    n_episodes: int = 0
    n_terminated: int = 0
    wall_s: float = 0.0
    cpu_s: float = 0.0

    def __len__(self) -> int:
        return len(self.labels)

    @staticmethod
    def concatenate(parts: list[Demonstrations]) -> Demonstrations:
        return Demonstrations(
            np.concatenate([p.obs for p in parts]),
            np.concatenate([p.labels for p in parts]),
            np.concatenate([p.executed for p in parts]),
            np.concatenate([p.episode_starts for p in parts]),
            sum(p.n_episodes for p in parts),
            sum(p.n_terminated for p in parts),
            sum(p.wall_s for p in parts),
            sum(p.cpu_s for p in parts),
        )

    def summary(self) -> dict[str, Any]:
        """Counts and the share of steps whose executed level was not the expert's."""
        return {
            "samples": len(self),
            "episodes": int(self.n_episodes),
            "terminated_episodes": int(self.n_terminated),
            "off_expert_fraction": float(np.mean(self.executed != self.labels)) if len(self) else 0.0,
            "wall_s": round(self.wall_s, 2),
            "cpu_s": round(self.cpu_s, 2),
        }


def dart_behaviour(probability: float, span: int, n_levels: int) -> Behaviour:
    """DART: the expert's level, or with ``probability`` a different level at most ``span``
    force levels away (uniform over those)."""
    if not 0.0 <= probability <= 1.0:
        raise ValueError(f"perturb_probability must lie in [0, 1], got {probability!r}")
    if span < 1:
        raise ValueError(f"perturb_span must be >= 1, got {span!r}")

    def behave(obs: np.ndarray, expert: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        out = expert.copy()
        for i in np.flatnonzero(rng.random(len(expert)) < probability):
            lo, hi = max(0, expert[i] - span), min(n_levels - 1, expert[i] + span)
            others = [k for k in range(lo, hi + 1) if k != expert[i]]
            out[i] = others[rng.integers(len(others))]
        return out

    return behave


def collect(
    env_kwargs: dict[str, Any],
    n_envs: int,
    steps_per_env: int,
    seed: int,
    make_expert: Callable[[], Any],
    behaviour: Behaviour | None = None,
    n_threads: int | None = 1,
) -> Demonstrations:
    """Run ``n_envs`` sub-environments of ``KneeExoVecEnv(**env_kwargs)`` (seeded ``seed``) for
    ``steps_per_env`` control periods each; at every step record the observation and the
    expert's decision, then apply ``behaviour(obs, labels, rng)`` (default: the expert's own
    levels) and tell the expert the applied level. Episodes restart automatically, the expert
    reset on the new episode's description. ``make_expert()`` builds one expert controller
    (e.g. ``lambda: make_controller("mpc-long")`` with the harness's registry)."""
    from exo_env.vector import KneeExoVecEnv

    t0, c0 = time.perf_counter(), time.process_time()
    venv = KneeExoVecEnv(n_envs, n_threads=n_threads, full_info=False, **env_kwargs)
    venv.seed(seed)
    obs = venv.reset()
    envs = venv.envs
    nominal = envs[0].describe().force_levels  # the order of VecForceLevelActions and of the expert's levels
    levels = LevelMap(nominal.commands, envs[0].hydraulics.n_rails)
    pool = ExpertPool(make_expert)
    rng = np.random.default_rng(seed)
    experts = [pool.acquire(seed + i, envs[i].describe()) for i in range(n_envs)]
    n = n_envs * steps_per_env
    out_obs = np.empty((n, obs.shape[1]), dtype=np.float32)
    labels = np.empty(n, dtype=np.int64)
    executed = np.empty(n, dtype=np.int64)
    starts = np.zeros(n, dtype=bool)
    starts[:n_envs] = True
    n_episodes = n_terminated = 0
    episode = 0
    for t in range(steps_per_env):
        rows = slice(t * n_envs, (t + 1) * n_envs)
        lab = np.array([levels.level(experts[i].act(obs[i].copy())) for i in range(n_envs)], dtype=np.int64)
        act = lab if behaviour is None else np.asarray(behaviour(obs, lab, rng), dtype=np.int64)
        for i in np.flatnonzero(act != lab):
            tell_applied_level(experts[i], int(act[i]))
        out_obs[rows], labels[rows], executed[rows] = obs, lab, act
        obs, _, dones, infos = venv.step(levels.commands[act])
        for i in np.flatnonzero(dones):
            n_episodes += 1
            n_terminated += bool(infos[i].get("terminated_by"))
            pool.release(experts[i])
            episode += 1
            experts[i] = pool.acquire(seed + n_envs + episode, envs[i].describe())
            if t + 1 < steps_per_env:
                starts[(t + 1) * n_envs + i] = True
    venv.close()
    return Demonstrations(
        out_obs,
        labels,
        executed,
        starts,
        n_episodes,
        n_terminated,
        time.perf_counter() - t0,
        time.process_time() - c0,
    )
