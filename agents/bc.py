"""Behaviour cloning of an SB3 actor from expert demonstrations, before PPO fine-tunes it.

The pipeline (``pretrain``, called by :func:`agents.ppo.train` when the configuration has a
``demonstrations`` section):

1. demonstrations of the expert with DART perturbations (:mod:`agents.demonstrations`);
2. the observation statistics of the PPO run's ``VecNormalize`` computed from them and frozen
   (:class:`FrozenRunningMeanStd`): the clone and the fine-tuned policy see the observation
   through the same affine map, and PPO's rollouts do not move it under the clone;
3. cloning (:func:`clone`): cross-entropy between the actor's force-level distribution and the
   expert's level, the actor's parameters only (the value network is left to step 5);
4. DAgger rounds: the clone in control (actions drawn from its distribution, as PPO's rollouts
   draw them), the expert labelling every visited state, the aggregate cloned again;
5. PPO fine-tuning, its first ``value_pretrain_steps`` with the actor frozen
   (:class:`ActorFreeze`): the value function learns the clone's returns under the run's reward
   normalisation before the first policy-gradient step, so the first updates are not driven by
   a random critic.

The clone before fine-tuning is written as a policy directory of its own (``bc_only/``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd

from agents.demonstrations import Demonstrations, collect, dart_behaviour

# time split of the last pretraining (stage -> seconds), written into policy.json
PRETRAIN_FILE = "pretrain.json"


class FrozenRunningMeanStd(RunningMeanStd):
    """Observation statistics that do not change (``update`` is a no-op): computed once from
    the demonstrations and kept through cloning and fine-tuning."""

    def update(self, arr: np.ndarray) -> None:  # noqa: ARG002 - frozen on purpose
        return None


def frozen_statistics(obs: np.ndarray) -> FrozenRunningMeanStd:
    """Mean and variance of ``obs`` (n, n_obs) as ``VecNormalize`` uses them."""
    rms = FrozenRunningMeanStd(shape=(obs.shape[1],))
    x = np.asarray(obs, dtype=np.float64)
    rms.mean, rms.var, rms.count = x.mean(axis=0), x.var(axis=0), float(len(x))
    return rms


def actor_parameters(policy: Any) -> list[Any]:
    """The parameters of an SB3 ``ActorCriticPolicy``'s actor (policy network and action head;
    with separate networks the value network shares none of them)."""
    return [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]


def _evaluate(policy: Any, x: Any, y: Any, batch: int) -> tuple[float, float]:
    """(mean cross-entropy [nats], accuracy of the argmax) of ``policy`` on ``x``, ``y``."""
    import torch

    loss = hits = 0.0
    with torch.no_grad():
        for i in range(0, len(y), batch):
            logits = policy.action_net(policy.mlp_extractor.forward_actor(x[i : i + batch]))
            loss += float(torch.nn.functional.cross_entropy(logits, y[i : i + batch], reduction="sum"))
            hits += float((logits.argmax(1) == y[i : i + batch]).sum())
    return loss / len(y), hits / len(y)


def clone(
    policy: Any,
    obs: np.ndarray,
    labels: np.ndarray,
    epochs: int,
    batch_size: int,
    learning_rate: float,
    seed: int,
    validation_fraction: float = 0.0,
) -> list[dict[str, float]]:
    """Fit the actor of ``policy`` (SB3 ``ActorCriticPolicy`` over a ``Discrete`` action space)
    to ``labels`` on the *normalised* observations ``obs`` by minimising the cross-entropy
    -log π(label | obs) with Adam (actor parameters only). Returns per epoch the training and,
    with ``validation_fraction`` > 0, held-out cross-entropy and accuracy."""
    import torch

    if len(obs) != len(labels) or len(labels) == 0:
        raise ValueError(f"obs and labels must be non-empty and of equal length, got {len(obs)} and {len(labels)}")
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(labels))
    n_val = int(round(validation_fraction * len(labels)))
    val, fit = order[:n_val], order[n_val:]
    x = torch.as_tensor(np.asarray(obs, dtype=np.float32))
    y = torch.as_tensor(np.asarray(labels, dtype=np.int64))
    params = actor_parameters(policy)
    opt = torch.optim.Adam(params, lr=learning_rate)
    policy.set_training_mode(True)
    history = []
    for epoch in range(epochs):
        perm = fit[rng.permutation(len(fit))]
        for i in range(0, len(perm), batch_size):
            b = torch.as_tensor(perm[i : i + batch_size])
            logits = policy.action_net(policy.mlp_extractor.forward_actor(x[b]))
            loss = torch.nn.functional.cross_entropy(logits, y[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
        row = {"epoch": epoch + 1}
        row["train_ce"], row["train_accuracy"] = _evaluate(policy, x[fit], y[fit], 8192)
        if n_val:
            row["val_ce"], row["val_accuracy"] = _evaluate(policy, x[val], y[val], 8192)
        history.append(row)
    policy.set_training_mode(False)
    return history


def learner_behaviour(policy: Any, normalize: Any) -> Any:
    """DAgger's behaviour: a level drawn from the clone's distribution for the normalised
    observation (``normalize``: the run's ``VecNormalize.normalize_obs``), with the collector's
    numpy generator (reproducible)."""
    import torch

    def behave(obs: np.ndarray, expert: np.ndarray, rng: np.random.Generator) -> np.ndarray:  # noqa: ARG001
        with torch.no_grad():
            x = torch.as_tensor(np.asarray(normalize(obs), dtype=np.float32))
            p = torch.softmax(policy.action_net(policy.mlp_extractor.forward_actor(x)), -1).numpy()
        u = rng.random(len(p))[:, None]
        return np.minimum((u > np.cumsum(p, axis=1)).sum(axis=1), p.shape[1] - 1).astype(np.int64)

    return behave


def actor_freeze(
    steps: int, split: dict[str, float], run_wall: Callable[[], float], ppo_start_s: float, out: Path
) -> Any:
    """An SB3 callback that keeps the actor's parameters fixed (no gradient) until the run has
    ``steps`` time steps: PPO's first updates then fit the value network alone. The wall time
    of that phase (``run_wall()``, the run's wall time over all its parts, less ``ppo_start_s``)
    goes to ``split["value_pretrain_wall_s"]`` and to ``out / pretrain.json``, so that a run
    resumed after the phase still reports it."""
    from stable_baselines3.common.callbacks import BaseCallback

    class ActorFreeze(BaseCallback):
        def _set(self, frozen: bool) -> None:
            for p in actor_parameters(self.model.policy):
                p.requires_grad_(not frozen)
            self.frozen = frozen

        def _on_training_start(self) -> None:
            self._set(self.num_timesteps < steps)

        def _on_rollout_end(self) -> None:  # the update that follows sees the actor unfrozen
            if self.frozen and self.num_timesteps >= steps:
                self._set(False)
                split["value_pretrain_wall_s"] = round(run_wall() - ppo_start_s, 2)
                update_pretrain_record(out, time_split={"value_pretrain_wall_s": split["value_pretrain_wall_s"]})

        def _on_step(self) -> bool:
            return True

    return ActorFreeze()


def update_pretrain_record(out: Path, time_split: dict[str, float] | None = None, **fields: Any) -> dict[str, Any]:
    """Merge ``time_split`` into ``out / pretrain.json``'s time split and set its top-level
    ``fields`` (written atomically); returns the record."""
    from agents.run_files import write_json

    path = out / PRETRAIN_FILE
    record = json.loads(path.read_text())
    record["time_split"].update(time_split or {})
    record.update(fields)
    write_json(path, record)
    return record


def _timed(split: dict[str, float], stage: str, t0: float, c0: float) -> None:
    split[f"{stage}_wall_s"] = round(split.get(f"{stage}_wall_s", 0.0) + time.perf_counter() - t0, 2)
    split[f"{stage}_cpu_s"] = round(split.get(f"{stage}_cpu_s", 0.0) + time.process_time() - c0, 2)


def pretrain(
    cfg: Any,
    model: Any,
    venv: Any,
    out: Path,
    write_policy: Any,
    make_expert: Callable[[], Any],
    progress: bool = True,
) -> dict[str, Any]:
    """Demonstrations, frozen normalisation, cloning and DAgger rounds for the fresh PPO
    ``model`` on ``venv`` (its ``VecNormalize``), as ``cfg.demonstrations`` / ``cfg.bc`` say;
    ``write_policy(model, venv, directory)`` writes the clone to ``out / "bc_only"``;
    ``make_expert()`` builds one expert controller. Returns (and writes to
    ``out / pretrain.json``) the time split and the cloning record."""
    d, b = cfg.demonstrations, cfg.bc
    split: dict[str, float] = {}
    say = print if progress else (lambda *a, **k: None)
    seed = cfg.seed + d["seed_offset"]

    t0, c0 = time.perf_counter(), time.process_time()
    dart = dart_behaviour(d["perturb_probability"], d["perturb_span"], int(venv.action_space.n))
    data = collect(cfg.env, d["n_envs"], d["steps_per_env"], seed, make_expert, dart, cfg.n_threads)
    _timed(split, "demonstrations", t0, c0)
    say(f"demonstrations (expert + DART): {data.summary()}", flush=True)
    venv.obs_rms = frozen_statistics(data.obs)  # the run's observation map, from here on fixed

    rounds: list[dict[str, Any]] = []
    parts: list[Demonstrations] = [data]
    for r in range(d["dagger_iterations"] + 1):
        if r > 0:
            t0, c0 = time.perf_counter(), time.process_time()
            behave = learner_behaviour(model.policy, venv.normalize_obs)
            part = collect(
                cfg.env,
                d["n_envs"],
                d["dagger_steps_per_env"],
                seed + 100_000 * r,
                make_expert,
                behave,
                cfg.n_threads,
            )
            _timed(split, "demonstrations", t0, c0)
            parts.append(part)
            say(f"DAgger round {r} (clone in control): {part.summary()}", flush=True)
        t0, c0 = time.perf_counter(), time.process_time()
        all_data = Demonstrations.concatenate(parts)
        history = clone(
            model.policy,
            venv.normalize_obs(all_data.obs),
            all_data.labels,
            b["epochs"],
            b["batch_size"],
            b["learning_rate"],
            cfg.seed + r,
            b["validation_fraction"],
        )
        _timed(split, "cloning", t0, c0)
        say(f"cloning round {r}: {history[-1]}", flush=True)
        rounds.append(
            {
                "round": r,
                "data": parts[-1].summary(),
                "clone_first_epoch": history[0],
                "clone_last_epoch": history[-1],
            }
        )

    t0, c0 = time.perf_counter(), time.process_time()
    write_policy(model, venv, out / "bc_only")
    _timed(split, "write_bc_only", t0, c0)
    record = {"time_split": split, "rounds": rounds, "samples": len(Demonstrations.concatenate(parts))}
    (out / PRETRAIN_FILE).write_text(json.dumps(record, indent=2) + "\n")
    return record
