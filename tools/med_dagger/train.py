"""Train ``med-dagger``: DAgger imitation of a landing-aware MPC on MedSwing-v0.

    python -m tools.med_dagger.train --config configs/med_dagger_reach.yaml --out DIR

Episodes start from the toe-off of a **train** walker of the gait library (plant = the
controllers' model = Table II, the start state perturbed by the environment's initial-state
noise, z_ref uniform in ``z_ref_range``, or with ``z_ref_within_reach`` over the part of it that
the start reaches, and ``initial_state_std`` a spread of the starts of its own). Round 0: the
expert in control, with DART perturbations of the applied torque; rounds 1…R: the learner in
control, the expert labelling every state the learner visits (it observes the same observations,
so its warm start and heel-strike memory follow the episode). After each round an MLP (tanh) is
fitted by least squares to the expert's normalised action a* = 2 u*/u_max − 1 over the
aggregate, warm-started from the round before.

The round is chosen on the **validation** walkers' toe-offs (``validation.seeds`` × the targets
of ``validation.z_ref``): the highest success rate (|z_hs − z_ref| ≤ 1 cm) over the targets the
plant can reach from that start (between its landings under u ≡ 0 and u ≡ u_max; a start whose
u ≡ 0 swing falls counts every target up to the u ≡ u_max landing), ties to the earlier round.

Writes to DIR, as a policy directory of ``agents.med_policy.MedDaggerController``:
``policy_weights.npz`` (the standardisation folded into the first layer; numpy inference),
``policy.json``, ``provenance.json``, ``config.yaml``, ``command.txt``, ``curves.csv`` and
``curves.png`` (per round: samples, training loss, agreement within 0.25 N·m, validation success
of the learner and of the expert). Progress is printed from the first second.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.med_policy import META_FILE, WEIGHTS_FILE, MedActor, write_weights
from baselines.med import MED_CONTROLLERS
from exo_env.gait.library import gaits_in_split
from exo_env.med.env import MedSwingEnv
from exo_env.outdir import atomic_output_dir
from exo_harness.med_swing import open_loop_landing

OBS_NAMES = ("theta1", "theta2", "theta1_rate", "theta2_rate", "z", "z_ref", "t_swing", "swing_phase", "torque_prev")
TOLERANCE_M = 0.01
AGREE_NM = 0.25  # a label within this of the expert's torque counts as agreement


def load_config(path: Path) -> dict[str, Any]:
    cfg = yaml.safe_load(path.read_text(encoding="utf-8"))
    for key in ("seed", "expert", "z_ref_range", "round0", "dagger", "policy", "training", "validation"):
        if key not in cfg:
            raise SystemExit(f"{path}: missing key '{key}'")
    if cfg["expert"] not in MED_CONTROLLERS:
        raise SystemExit(f"{path}: expert {cfg['expert']!r} is not a MedSwing baseline ({', '.join(MED_CONTROLLERS)})")
    spread = cfg.get("initial_state_std")
    ok = isinstance(spread, list) and len(spread) == 2
    if spread is not None and not (ok and all(isinstance(v, (int, float)) and 0 <= v < 1 for v in spread)):
        raise SystemExit(f"{path}: initial_state_std must be [σ_θ rad, σ_θ̇ rad/s], each in [0, 1), got {spread!r}")
    return cfg


class Learner:
    """The numpy policy of the current round (the shipped actor's arithmetic)."""

    def __init__(self, actor: MedActor, index: np.ndarray) -> None:
        self.actor, self.index = actor, index

    def torque(self, obs: np.ndarray, u_max: float) -> float:
        a = float(self.actor.action(np.asarray(obs, np.float32)[self.index])[0])
        return 0.5 * (a + 1.0) * u_max


def episode(
    env: MedSwingEnv, seed: int, z_ref: float, expert_name: str, learner: Learner | None, rng, dart: tuple[float, float]
) -> tuple[list[np.ndarray], list[float], dict]:
    """One swing: the observations and the expert's torques at every step, and the final info.
    The learner applies its torque when given, else the expert (DART: with probability p a
    torque drawn around the expert's, std σ, clipped)."""
    obs, _ = env.reset(seed=seed, options={"z_ref": z_ref})
    expert = MED_CONTROLLERS[expert_name]()
    expert.reset(seed, env.describe())
    u_max = float(env.torque_limits[1])
    X, Y = [], []
    while True:
        u_star = float(expert.act(obs)[0])
        if obs[env.observation_names.index("prosthetic_swing")] > 0.5:
            X.append(np.asarray(obs, np.float64).copy())
            Y.append(u_star)
        if learner is not None:
            u = learner.torque(obs, u_max)
        elif dart[0] > 0.0 and rng.random() < dart[0]:
            u = u_star + dart[1] * rng.standard_normal()
        else:
            u = u_star
        obs, _, terminated, truncated, info = env.step(np.array([min(max(u, 0.0), u_max)], np.float32))
        if terminated or truncated:
            return X, Y, info


def target_within_reach(env: MedSwingEnv, seed: int, span: Sequence[float], rng, default: float) -> float:
    """A target uniform over the part of ``span`` that this start reaches (between its landings
    under u ≡ 0, or the span's low end where that swing falls, and u ≡ u_max); ``default`` where
    no constant torque lands it or the part is empty."""
    lo, hi = (open_loop_landing(env, seed, u) for u in (0.0, float(env.torque_limits[1])))
    if hi is None:
        return default
    a, b = max(float(span[0]), lo if lo is not None else float(span[0])), min(float(span[1]), hi)
    return float(rng.uniform(a, b)) if b > a else default


def reachable(env: MedSwingEnv, seed: int, z_ref: float) -> bool:
    """Whether z_ref lies between the plant's landings under u ≡ 0 and u ≡ u_max from this start
    (z_ref does not change the swing; a start that falls under u ≡ 0 reaches up to u_max's landing)."""
    lo, hi = (open_loop_landing(env, seed, u) for u in (0.0, float(env.torque_limits[1])))
    if hi is None:
        return False
    return (lo is None or lo <= z_ref) and z_ref <= hi


def fit(net, optimizer, X: np.ndarray, A: np.ndarray, mean, std, cfg: dict, rng) -> float:
    import torch

    Xt = torch.as_tensor((X - mean) / std, dtype=torch.float32)
    At = torch.as_tensor(A[:, None], dtype=torch.float32)
    bs = int(cfg["batch_size"])
    loss = float("nan")
    for _ in range(int(cfg["epochs"])):
        order = rng.permutation(len(Xt))
        total = 0.0
        for i in range(0, len(order), bs):
            idx = torch.as_tensor(order[i : i + bs])
            optimizer.zero_grad()
            pred = torch.clamp(net(Xt[idx]), -1.0, 1.0)
            batch = torch.mean((pred - At[idx]) ** 2)
            batch.backward()
            optimizer.step()
            total += float(batch.detach()) * len(idx)
        loss = total / len(order)
    return loss


def layers_folded(net, mean: np.ndarray, std: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The network's (W, b) with the standardisation folded into the first layer: W' = W/σ,
    b' = b − W μ/σ (exact), so the shipped actor reads the raw observation."""
    import torch

    layers = [
        (m.weight.detach().numpy().astype(np.float64), m.bias.detach().numpy().astype(np.float64))
        for m in net
        if isinstance(m, torch.nn.Linear)
    ]
    W0, b0 = layers[0]
    layers[0] = (W0 / std, b0 - (W0 / std) @ mean)
    return [(w.astype(np.float32), b.astype(np.float32)) for w, b in layers]


def validation_walkers(v: dict) -> list[str]:
    """The validation walkers: ``gaits`` (names, all in the validation split) if given, else the split."""
    split = gaits_in_split(v["walkers"])
    names = list(v.get("gaits") or split)
    stray = [n for n in names if n not in split]
    if stray:
        raise SystemExit(f"validation.gaits: {', '.join(stray)} not in the '{v['walkers']}' split")
    return names


def validate(cfg: dict, learner: Learner | None, expert_name: str, cache: dict) -> dict:
    """Success over the validation walkers' toe-offs × seeds × targets, on the reachable ones."""
    v = cfg["validation"]
    ok = n = falls = 0
    for walker in validation_walkers(v):
        env = MedSwingEnv(gait=walker, randomize={"initial_state": True})
        for seed in v["seeds"]:
            for z_ref in v["z_ref"]:
                key = (walker, seed, z_ref)
                if key not in cache:
                    cache[key] = reachable(env, seed, z_ref)
                if not cache[key]:
                    continue
                _, _, info = episode(env, seed, z_ref, expert_name, learner, None, (0.0, 0.0))
                landed = info["terminated_by"] == "heel_strike"
                n += 1
                falls += not landed
                ok += int(landed and abs(info["z_hs"] - z_ref) <= TOLERANCE_M)
    return {"success": ok / max(n, 1), "runs": n, "falls": falls}


def curves_figure(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = [row["round"] for row in rows]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    ax[0].plot(r, [row["train_mse"] for row in rows], "o-")
    ax[0].set(xlabel="round", ylabel="training MSE of a (normalised torque)", yscale="log")
    ax[1].plot(r, [row["agreement"] for row in rows], "o-")
    ax[1].set(xlabel="round", ylabel=f"agreement (|u − u*| ≤ {AGREE_NM} N·m)")
    ax[2].plot(r, [row["val_success"] for row in rows], "o-", label="learner")
    ax[2].axhline(rows[0]["expert_val_success"], color="k", ls="--", label="expert")
    ax[2].set(xlabel="round", ylabel="validation success (reachable targets)")
    ax[2].legend()
    fig.suptitle("med-dagger: DAgger imitation of the landing-aware NMPC on MedSwing-v0")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    import torch

    torch.set_num_threads(int(cfg.get("torch_threads", 1)))
    torch.manual_seed(int(cfg["seed"]))
    rng = np.random.default_rng(int(cfg["seed"]))
    t_start, cpu_start = time.perf_counter(), time.process_time()
    walkers = gaits_in_split("train")
    # the training starts' spread about each toe-off (default: the environment's initial-state noise)
    spread = tuple(float(v) for v in cfg["initial_state_std"]) if cfg.get("initial_state_std") else True
    envs = {w: MedSwingEnv(gait=w, randomize={"initial_state": spread}) for w in walkers}
    index = np.array([envs[walkers[0]].observation_names.index(n) for n in OBS_NAMES])
    u_max = float(envs[walkers[0]].torque_limits[1])
    print(f"med-dagger: {len(walkers)} train walkers, expert {cfg['expert']}", flush=True)
    expert_val = validate(cfg, None, cfg["expert"], cache := {})
    print(f"  expert on the validation walkers: {expert_val}", flush=True)
    net_arch = [int(k) for k in cfg["policy"]["net_arch"]]
    mods: list[Any] = []
    width = len(OBS_NAMES)
    for k in net_arch:
        mods += [torch.nn.Linear(width, k), torch.nn.Tanh()]
        width = k
    mods.append(torch.nn.Linear(width, 1))
    net = torch.nn.Sequential(*mods)
    optimizer = torch.optim.Adam(net.parameters(), lr=float(cfg["training"]["learning_rate"]))
    X_all: list[np.ndarray] = []
    Y_all: list[float] = []
    learner: Learner | None = None
    mean = std = None
    rows: list[dict] = []
    best: tuple[float, int, list] | None = None
    seed_counter = 0
    n_rounds = 1 + int(cfg["dagger"]["rounds"])
    for rnd in range(n_rounds):
        n_ep = int(cfg["round0"]["episodes"] if rnd == 0 else cfg["dagger"]["episodes"])
        dart = (float(cfg["round0"]["perturb_probability"]), float(cfg["round0"]["perturb_std_nm"]))
        t0 = time.perf_counter()
        agree = total = 0
        for e in range(n_ep):
            walker = walkers[e % len(walkers)]
            z_ref = float(rng.uniform(*cfg["z_ref_range"]))
            if cfg.get("z_ref_within_reach"):
                z_ref = target_within_reach(envs[walker], seed_counter, cfg["z_ref_range"], rng, z_ref)
            X, Y, _ = episode(envs[walker], seed_counter, z_ref, cfg["expert"], learner, rng, dart)
            seed_counter += 1
            if learner is not None:
                for x, y in zip(X, Y, strict=True):
                    agree += abs(learner.torque(x, u_max) - y) <= AGREE_NM
                    total += 1
            X_all += [x[index] for x in X]
            Y_all += Y
            if (e + 1) % 40 == 0:
                done = f"{e + 1}/{n_ep} episodes, {len(Y_all)} samples"
                print(f"  round {rnd}: {done} ({time.perf_counter() - t0:.0f} s)", flush=True)
        X_arr, A_arr = np.array(X_all), 2.0 * np.array(Y_all) / u_max - 1.0
        if mean is None:  # the standardisation of round 0's data, frozen
            mean, std = X_arr.mean(axis=0), np.maximum(X_arr.std(axis=0), 1e-6)
        mse = fit(net, optimizer, X_arr, A_arr, mean, std, cfg["training"], rng)
        layers = layers_folded(net, mean, std)
        learner = Learner(MedActor(layers, "ppo"), index)
        val = validate(cfg, learner, cfg["expert"], cache)
        row = {
            "round": rnd,
            "samples": len(Y_all),
            "train_mse": mse,
            "agreement": agree / total if total else float("nan"),
            "val_success": val["success"],
            "val_falls": val["falls"],
            "val_runs": val["runs"],
            "expert_val_success": expert_val["success"],
            "collect_fit_s": time.perf_counter() - t0,
        }
        rows.append(row)
        print(
            f"  round {rnd}: MSE {mse:.4f}, agreement {row['agreement']:.3f}, validation success "
            f"{val['success']:.3f} ({val['falls']} falls of {val['runs']}; expert {expert_val['success']:.3f}) "
            f"({row['collect_fit_s']:.0f} s)",
            flush=True,
        )
        if best is None or val["success"] > best[0] + 1e-12:
            best = (val["success"], rnd, layers)
    assert best is not None
    chosen = best[1]
    with atomic_output_dir(args.out, overwrite=True) as tmp:
        write_weights(tmp / WEIGHTS_FILE, best[2], "ppo")
        meta = {
            "format_version": 1,
            "env_id": "exo_env/MedSwing-v0",
            "algorithm": "dagger",
            "observation_names": list(OBS_NAMES),
            "torque_limits": [0.0, u_max],
            "action": "a in [-1, 1]; torque u = u_lo + (a + 1) / 2 * (u_hi - u_lo)",
            "net_arch": net_arch,
            "activation": "tanh",
            "expert": cfg["expert"],
            "round": chosen,
            "samples": rows[chosen]["samples"],
            "wall_time_s": round(time.perf_counter() - t_start, 1),
            "cpu_time_s": round(time.process_time() - cpu_start, 1),
        }
        (tmp / META_FILE).write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
        v = cfg["validation"]
        provenance = {
            "source": f"this project: python -m tools.med_dagger.train --config {args.config.as_posix()} --out OUT_DIR "
            f"(seed {cfg['seed']}); DAgger imitation of {cfg['expert']}",
            "tuned_on": {
                "gaits": walkers,
                "seeds": [[0, seed_counter - 1]],
                "note": "training episodes from the train walkers' toe-offs (Table II, perturbed start, z_ref uniform)",
            },
            "selected_on": {
                "gaits": validation_walkers(v),
                "seeds": [[min(v["seeds"]), max(v["seeds"])]],
                "note": f"round {chosen} of {n_rounds} by the highest success on the reachable validation targets "
                f"({rows[chosen]['val_success']:.3f}; the expert {expert_val['success']:.3f})",
            },
        }
        (tmp / "provenance.json").write_text(json.dumps(provenance, indent=1) + "\n", encoding="utf-8")
        (tmp / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False), encoding="utf-8")
        (tmp / "command.txt").write_text(
            f"python -m tools.med_dagger.train --config {args.config.as_posix()} --out OUT_DIR\n", encoding="utf-8"
        )
        with open(tmp / "curves.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        curves_figure(rows, tmp / "curves.png")
    success = rows[chosen]["val_success"]
    print(f"chosen: round {chosen} (validation success {success:.3f}); {meta['wall_time_s']} s -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
