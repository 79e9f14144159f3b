"""Training-speed benchmark (``python -m tools.bench train``): the compiled vectorised environment against
Stable-Baselines3's ``DummyVecEnv`` and ``SubprocVecEnv`` of ``KneeExoEnv``, and the decision
time of a small PPO policy.

As in ``tools.bench.env``, the candidates are timed in the same process in short interleaved
chunks (so that load from elsewhere on the machine slows all alike) with the same pre-drawn
actions, resetting at episode ends; steps/s is per sub-environment step (a vector step of N
environments counts N), and each ratio is the median over chunks of the per-chunk ratio.

Two action workloads (``WORKLOADS``), because a plant step's cost depends on what the valves
do: random commands keep every chamber switching (the plant's worst case, and what PPO sends
at the start of training), a controller's commands switch a few times per gait cycle (what a
trained policy sends).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from exo_env.env import KneeExoEnv

REQUIRED_RATIO = 5.0  # compiled vectorised env vs DummyVecEnv at N = 16
REQUIRED_DECISION_US = 100.0  # PPO policy decision (median), torch
REQUIRED_NUMPY_DECISION_US = 20.0  # the shipped policy's decision as exo compare takes it (numpy forward pass)


# ------------------------------------------------------------------------------ vector envs
class _VecStepper:
    """Steps a vectorised environment through pre-drawn actions (``gym_api``: a Gymnasium
    VectorEnv, else an SB3 VecEnv; both reset sub-environments themselves)."""

    def __init__(self, venv: Any, actions: np.ndarray, seed: int, gym_api: bool = False) -> None:
        self.venv, self.actions, self.k = venv, actions, 0
        if gym_api:
            venv.reset(seed=seed)
        else:
            venv.seed(seed)
            venv.reset()

    def run(self, n: int) -> float:
        """Seconds taken by the next ``n`` vector steps."""
        venv, actions, m = self.venv, self.actions, len(self.actions)
        t0 = time.perf_counter()
        for _ in range(n):
            venv.step(actions[self.k % m])
            self.k += 1
        return time.perf_counter() - t0


WORKLOADS = {
    "random": "uniform random valve commands (every chamber switches with probability 1/2 each period: "
    "the plant's most expensive steps, and what PPO sends early in training)",
    "controller": "PD + FSA2's commands, recorded in closed loop on each sub-environment and replayed "
    "(about 20 force switches per gait cycle)",
    "policy": "the shipped PPO policy's sampled (stochastic, as in training) commands, recorded in closed "
    "loop and replayed: what training sends once the policy has learnt",
}


class _SampledPolicy:
    """The shipped policy choosing as it does during training: a sample of its action
    distribution (not the argmax), from a torch generator seeded at reset."""

    name = "ppo-sampled"

    def __init__(self) -> None:
        import torch

        from agents.ppo_controller import PPOController

        self.ctl, self.torch = PPOController(), torch
        self.required_preview_steps = self.ctl.required_preview_steps
        self.required_env_options = self.ctl.required_env_options

    def reset(self, seed: int | None, description: Any) -> None:
        self.ctl.reset(seed, description)
        self.generator = self.torch.Generator().manual_seed(int(seed or 0))

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.ctl.sample(obs, self.generator)


def controller_actions(n_envs: int, seed: int = 0, controller: str = "pd-fsa2") -> np.ndarray:
    """Valve commands (n_steps, n_envs, 4) of ``controller`` (a registered controller name, or
    ``"ppo-sampled"``: ``_SampledPolicy``) in closed loop on ``KneeExoEnv`` seeded ``seed + i``,
    one episode per sub-environment (cut to the shortest episode).

    Measurement noise enters the observations only, so replaying a sub-environment's commands
    from the same initial state reproduces its closed-loop trajectory whatever noise it draws."""
    from exo_harness.harness import make_controller, required_env_options, required_preview_steps

    ctl = _SampledPolicy() if controller == "ppo-sampled" else make_controller(controller)
    # a longer reference preview (the default is 2) changes the observation, not the plant
    need = required_preview_steps(ctl)
    episodes = []
    for i in range(n_envs):
        env = KneeExoEnv(**({"preview_steps": need} if need > 2 else {}), **required_env_options(ctl))
        obs, _ = env.reset(seed=seed + i)
        ctl.reset(seed + i, env.describe())
        commands = []
        while True:
            command = np.asarray(ctl.act(obs), dtype=np.int64)
            commands.append(command)
            obs, _, terminated, truncated, _ = env.step(command)
            if terminated or truncated:
                break
        episodes.append(np.array(commands))
        env.close()
    n = min(len(e) for e in episodes)
    return np.stack([e[:n] for e in episodes], axis=1)


def _shipped_policy_available() -> bool:
    try:
        _SampledPolicy()
    except (ImportError, FileNotFoundError):
        return False
    return True


def _time_candidates(
    candidates: dict[str, tuple[Any, bool]],
    actions: np.ndarray,
    seed: int,
    n_chunks: int,
    rounds: int,
    chunk: int,
    label: str,
) -> dict[str, dict[str, Any]]:
    """Interleaved chunk timings of the candidates on one action sequence; ratios to DummyVecEnv."""
    n_envs = actions.shape[1]
    names = list(candidates)
    steppers = {name: _VecStepper(v, actions, seed, gym_api) for name, (v, gym_api) in candidates.items()}
    for s in steppers.values():
        s.run(max(5, chunk // 2))  # warm-up (compilation, caches, worker start)
    times: dict[str, list[float]] = {name: [] for name in names}
    for r in range(rounds):
        for _ in range(n_chunks):
            for name in names:
                times[name].append(steppers[name].run(chunk))
        rate = {name: chunk * n_envs / np.median(t) for name, t in times.items()}
        print(
            f"  {label}, round {r + 1}/{rounds}: "
            + "   ".join(f"{name} {rate[name]:8.0f}" for name in names)
            + "  steps/s",
            flush=True,
        )
    t_dummy = np.array(times["DummyVecEnv"])
    table = {}
    for name in names:
        ratios = t_dummy / np.array(times[name])
        table[name] = {
            "steps_per_s": float(chunk * n_envs / np.median(times[name])),
            "ratio_to_dummy": float(np.median(ratios)),
            "ratio_quartiles": [float(q) for q in np.percentile(ratios, [25, 75])],
        }
    return table


def bench_train(
    n_envs: int = 16,
    n_steps: int = 20000,
    rounds: int = 3,
    seed: int = 0,
    chunk: int = 25,
    subproc: bool = True,
    ppo_calls: int = 3000,
    workloads: tuple[str, ...] = tuple(WORKLOADS),
) -> dict[str, Any]:
    """Sub-environment steps per second of N = ``n_envs`` KneeExo-v0 plants under each of
    ``workloads`` (``WORKLOADS``; "policy" only when a policy ships and torch is installed):
    ``KneeExoVecEnv`` (numba's thread count, also without the physics infos, and one thread),
    ``KneeExoVectorEnv`` (Gymnasium API), ``DummyVecEnv`` and ``SubprocVecEnv`` (fork; random
    actions only) of ``KneeExoEnv``; ratios to ``DummyVecEnv``; and the PPO decision time
    (``ppo_decision_time``). ``n_steps`` sub-environment steps per candidate, workload and round,
    in chunks of ``chunk`` vector steps."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from exo_env.vector import KneeExoVecEnv, KneeExoVectorEnv

    if not (isinstance(n_envs, int) and n_envs >= 1):
        raise ValueError(f"n_envs must be an integer >= 1, got {n_envs!r}")
    unknown = [w for w in workloads if w not in WORKLOADS]
    if unknown or not workloads:
        raise ValueError(f"workloads must be a non-empty selection of {list(WORKLOADS)}, got {list(workloads)!r}")
    fns = [KneeExoEnv for _ in range(n_envs)]
    n_rails = KneeExoEnv().hydraulics.n_rails
    action_sets = {
        "random": lambda: np.random.default_rng(seed).integers(0, n_rails, size=(400, n_envs, 4)),
        "controller": lambda: controller_actions(n_envs, seed),
        "policy": lambda: controller_actions(n_envs, seed, "ppo-sampled"),
    }
    if "policy" in workloads and not _shipped_policy_available():
        if workloads == ("policy",):
            raise ValueError("the policy workload needs torch and the shipped PPO policy (agents/policies/ppo)")
        print("  (no shipped PPO policy or no torch: the policy workload is left out)", flush=True)
        workloads = tuple(w for w in workloads if w != "policy")
    n_chunks = max(1, n_steps // (chunk * n_envs))
    threads = main = train = None
    results = {}
    for workload in workloads:
        # the worker processes fork before any thread pool exists in this process
        candidates: dict[str, tuple[Any, bool]] = {}
        if subproc and workload == "random":
            candidates["SubprocVecEnv (fork)"] = (SubprocVecEnv(fns, start_method="fork"), False)
        compiled = KneeExoVecEnv(n_envs)
        threads = compiled.n_threads
        plural = "s" if threads > 1 else ""
        main = f"KneeExoVecEnv, {threads} thread{plural}"
        train = main + ", full_info=False"
        candidates[main] = (compiled, False)
        candidates[train] = (KneeExoVecEnv(n_envs, full_info=False), False)
        if threads > 1:
            candidates["KneeExoVecEnv, 1 thread"] = (KneeExoVecEnv(n_envs, n_threads=1), False)
        candidates[f"KneeExoVectorEnv (Gymnasium), {threads} thread{plural}"] = (KneeExoVectorEnv(n_envs), True)
        candidates["DummyVecEnv"] = (DummyVecEnv(fns), False)
        table = _time_candidates(candidates, action_sets[workload](), seed, n_chunks, rounds, chunk, workload)
        for v, _ in candidates.values():
            v.close()
        results[workload] = {
            "description": WORKLOADS[workload],
            "table": table,
            "ratio": table[train]["ratio_to_dummy"],
            "ratio_full_info": table[main]["ratio_to_dummy"],
        }
    return {
        "n_envs": n_envs,
        "n_steps": n_steps,
        "rounds": rounds,
        "chunk_vector_steps": chunk,
        "threads": threads,
        "main": main,
        "train": train,
        "workloads": results,
        "required_ratio": REQUIRED_RATIO,
        "ppo": ppo_decision_time(n_calls=ppo_calls, seed=seed) if ppo_calls > 0 else None,
    }


# ------------------------------------------------------------------------------ PPO decision
@contextlib.contextmanager
def _inference_settings(tuned: bool) -> Iterator[None]:
    """torch settings for single-observation inference: one intra-op thread and no argument
    validation of the action distributions (both restored afterwards)."""
    import torch
    from torch.distributions import Distribution

    threads, validate = torch.get_num_threads(), Distribution._validate_args
    if tuned:
        torch.set_num_threads(1)
        Distribution.set_default_validate_args(False)
    try:
        yield
    finally:
        torch.set_num_threads(threads)
        Distribution.set_default_validate_args(validate)


def _median_us(fn: Callable[[np.ndarray], Any], observations: list[np.ndarray], n_calls: int) -> dict[str, float]:
    for k in range(200):
        fn(observations[k % len(observations)])
    dts = np.empty(n_calls)
    for k in range(n_calls):
        obs = observations[k % len(observations)]
        t0 = time.perf_counter()
        fn(obs)
        dts[k] = time.perf_counter() - t0
    q10, q50, q90 = np.percentile(dts, [10, 50, 90]) * 1e6
    return {"median_us": float(q50), "p10_us": float(q10), "p90_us": float(q90)}


def _actor(policy: Any) -> Callable[[np.ndarray], Any]:
    """The deterministic action of an SB3 actor-critic policy straight from its actor modules
    (``agents.ppo_controller.deterministic_action``, eval mode set once), which is the mode
    ``predict(..., deterministic=True)`` returns."""
    from agents.ppo_controller import deterministic_action

    policy.set_training_mode(False)
    nvec = getattr(policy.action_space, "nvec", None)
    sizes = None if nvec is None else [int(k) for k in nvec]
    return lambda obs: deterministic_action(policy, obs, sizes)


def ppo_decision_time(n_calls: int = 3000, seed: int = 0, net_arch: tuple[int, ...] = (64, 64)) -> dict[str, Any]:
    """Median time [µs] of ``PPO.predict(obs, deterministic=True)`` on one observation, for an
    untrained SB3 ``MlpPolicy`` (hidden layers ``net_arch``, CPU) over the force-level actions
    (``ForceLevelActions``: Discrete(16)) and over the valve commands (MultiDiscrete([2]*4)),
    with torch's defaults and with the inference settings (``_inference_settings``); and, with
    those settings, of the same decision taken straight from the policy's actor modules
    (``_actor``; checked to equal ``predict``). With a shipped policy, also its ``PPOController.act``
    (numpy forward pass, the headline, ``REQUIRED_NUMPY_DECISION_US``) and the same decision with
    SB3's torch modules, interleaved in the same run and checked equal. The observations are
    states of episodes under random actions."""
    from stable_baselines3 import PPO

    from exo_env.wrappers import ForceLevelActions

    probe = KneeExoEnv()
    obs, _ = probe.reset(seed=seed)
    probe.action_space.seed(seed)
    observations = [obs]
    for _ in range(255):
        obs, _, term, trunc, _ = probe.step(probe.action_space.sample())
        observations.append(obs)
        if term or trunc:
            obs, _ = probe.reset()
    out: dict[str, Any] = {"net_arch": list(net_arch), "n_calls": n_calls}
    for label, env in (("force_levels", ForceLevelActions(KneeExoEnv())), ("valves", KneeExoEnv())):
        model = PPO(
            "MlpPolicy",
            env,
            seed=seed,
            device="cpu",
            n_steps=64,
            batch_size=64,
            policy_kwargs={"net_arch": list(net_arch)},
        )

        def predict(o: np.ndarray, model: Any = model) -> Any:
            return model.predict(o, deterministic=True)

        for tuned in (False, True):
            with _inference_settings(tuned):
                out[f"{label}_{'tuned' if tuned else 'default'}"] = _median_us(predict, observations, n_calls)
        act = _actor(model.policy)
        if not all(np.array_equal(act(o), predict(o)[0]) for o in observations):
            raise RuntimeError("the actor's argmax disagrees with PPO.predict(deterministic=True)")
        with _inference_settings(True):
            out[f"{label}_actor"] = _median_us(act, observations, n_calls)
        env.close()
    # the decision as exo compare takes it: the shipped policy's controller (normalisation, the
    # numpy forward pass of agents.mlp_policy, argmax), when the repository ships one, and the
    # same decision with SB3's torch modules (the controller's former path), in the same run
    out["headline"], out["required_us"] = "force_levels_actor", REQUIRED_DECISION_US
    try:
        from agents.ppo_controller import PPOController

        ctl = PPOController()
    except (ImportError, FileNotFoundError):
        pass
    else:
        ctl.reset(seed, probe.describe())
        torch_act = _shipped_torch_act(ctl)
        if not all(np.array_equal(ctl.act(o), torch_act(o)) for o in observations):
            raise RuntimeError("the numpy forward pass disagrees with the torch policy's deterministic action")
        with _inference_settings(True):
            for _ in range(3):  # interleaved: load from elsewhere on the machine slows both alike
                for key, fn in (("shipped_controller", ctl.act), ("shipped_torch", torch_act)):
                    out.setdefault(f"_{key}", []).append(_median_us(fn, observations, max(1, n_calls // 3)))
        for key in ("shipped_controller", "shipped_torch"):
            parts = out.pop(f"_{key}")
            out[key] = {q: float(np.median([p[q] for p in parts])) for q in parts[0]}
        out["shipped_action_space"] = ctl.meta["action_space"]
        out["headline"], out["required_us"] = "shipped_controller", REQUIRED_NUMPY_DECISION_US
    out["median_us"] = out[out["headline"]]["median_us"]
    return out


def _shipped_torch_act(ctl: Any) -> Callable[[np.ndarray], np.ndarray]:
    """``ctl.act`` with SB3's torch actor modules in place of the numpy forward pass."""
    from agents.ppo_controller import _load_policy_network, deterministic_action

    policy = _load_policy_network(ctl.policy_dir / "policy.zip", ctl.actor.n_obs, ctl.meta)
    sizes = ctl.actor.sizes
    return lambda obs: ctl._command(deterministic_action(policy, ctl.normalize(obs), sizes))


# ------------------------------------------------------------------------------ report
def print_train_report(res: dict[str, Any]) -> None:
    n = res["n_envs"]
    for workload, w in res["workloads"].items():
        print(f"N = {n} environments, {workload} actions: {w['description']}; steps/s per sub-environment step")
        print(f"{'':52s} {'steps/s':>10s} {'x DummyVecEnv':>14s}  (chunk quartiles)")
        for name, row in w["table"].items():
            q1, q3 = row["ratio_quartiles"]
            print(f"{name:52s} {row['steps_per_s']:10.0f} {row['ratio_to_dummy']:13.2f}x  ({q1:.2f}-{q3:.2f})")
    need = res["required_ratio"]
    print(f"{res['train']} (the training configuration) vs DummyVecEnv, {need:.0f}x required:")
    for workload, w in res["workloads"].items():
        ok = "meets" if w["ratio"] >= need else "BELOW"
        print(
            f"  {workload + ' actions':20s} {w['ratio']:5.2f}x ({ok} the requirement; "
            f"{w['ratio_full_info']:.2f}x with full infos)"
        )
    ppo = res.get("ppo")
    if ppo:
        arch = "x".join(str(k) for k in ppo["net_arch"])
        print(f"PPO MlpPolicy ({arch}) predict(obs, deterministic=True), one observation, median (p10-p90) µs:")
        for label, title in (("force_levels", "force levels, Discrete(16)"), ("valves", "valves, MultiDiscrete")):
            for kind, note in (
                ("default", "predict, torch defaults"),
                ("tuned", "predict, 1 thread, no validation"),
                ("actor", "actor modules + argmax, same settings"),
            ):
                m = ppo[f"{label}_{kind}"]
                print(f"  {title:28s} {note:38s} {m['median_us']:7.1f} ({m['p10_us']:.0f}-{m['p90_us']:.0f})")
        if "shipped_controller" in ppo:
            for key, note in (
                ("shipped_torch", "same decision, torch actor modules"),
                ("shipped_controller", "PPOController.act, numpy (exo compare)"),
            ):
                m = ppo[key]
                print(
                    f"  {'shipped policy (' + ppo['shipped_action_space'] + ')':28s} "
                    f"{note:38s} {m['median_us']:7.1f} ({m['p10_us']:.0f}-{m['p90_us']:.0f})"
                )
        what = (
            "the shipped policy's PPOController.act, numpy"
            if ppo["headline"] == "shipped_controller"
            else "force levels, actor modules + argmax"
        )
        ok = "meets" if ppo["median_us"] <= ppo["required_us"] else "ABOVE"
        print(f"decision time {ppo['median_us']:.1f} µs ({what}; {ok} the {ppo['required_us']:.0f} µs requirement)")


def main(argv: list[str] | None = None) -> int:
    import argparse
    import json
    from pathlib import Path

    p = argparse.ArgumentParser(prog="python -m tools.bench train", description=__doc__.split("\n\n")[0])
    p.add_argument("--envs", type=int, default=16)
    p.add_argument("--steps", type=int, default=20000, help="sub-environment steps per candidate and round")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-subproc", action="store_true", help="leave out SubprocVecEnv")
    p.add_argument(
        "--workloads",
        nargs="+",
        choices=list(WORKLOADS),
        default=list(WORKLOADS),
        help="action sequences to time (default: all)",
    )
    p.add_argument("--ppo-calls", type=int, default=3000, help="timed PPO decisions per setting (0: skip)")
    p.add_argument("--json", help="also write the figures to this JSON file")
    args = p.parse_args(argv)
    print(f"vectorised KneeExo-v0 (N = {args.envs}) vs SB3 DummyVecEnv / SubprocVecEnv, same process ...", flush=True)
    res = bench_train(
        n_envs=args.envs,
        n_steps=args.steps,
        rounds=args.rounds,
        seed=args.seed,
        subproc=not args.no_subproc,
        ppo_calls=args.ppo_calls,
        workloads=tuple(args.workloads),
    )
    print_train_report(res)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
