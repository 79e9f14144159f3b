"""Train the ``dagger`` controller: imitation of ``mpc-long`` with memory, by DAgger.

    python -m tools.dagger.train --config configs/dagger.yaml --out DIR [--resume] [--overwrite] [--quiet]

Round 0: the expert in control with DART perturbations (a level at most ``perturb_span`` away
on a share ``perturb_probability`` of the steps), the expert's level the label. Rounds 1 … R:
the learner in control (greedy), the expert labelling every state the learner visits; the
data of every round aggregated and the network trained on the whole aggregate again,
warm-started (cross-entropy, Adam, ``epochs`` passes per round). The feature statistics are
those of round 0's data, frozen. Data come from the **train** walkers only
(:mod:`tools.dagger.collect`); after each round every hysteresis value of the configuration is
validated on the **validation** walkers (:mod:`tools.dagger.validate`, seeds below the
evaluation seeds), and at the end one (round, hysteresis) is chosen by the rule stated there.

``DIR`` receives, as the run goes:

* ``config.yaml`` (the configuration as read), ``command.txt``;
* ``validation_reference.json``: ``mpc-long`` on the validation runs;
* ``rounds/round_NN/``: ``data.npz`` (the round's observations, noise, labels, applied levels,
  written as soon as they are collected), then the round's policy (``policy_weights.npz``,
  ``normalization.json``, ``policy.json``), ``trainer.pt`` (network, optimiser and shuffling
  state: what ``--resume`` continues from) and ``round.json`` (its numbers and validation; a
  round with it is complete);
* ``curves.csv``, ``curves.png`` and ``validation.csv`` (every candidate), rewritten after each round;

and at the end the chosen policy (``policy_weights.npz``, ``normalization.json``, ``policy.json``
with the chosen hysteresis), ``choice.json`` (the rule, the candidates, the choice) and
``provenance.json`` (docs/PROTOCOL.md). Ctrl-C or SIGTERM stops the run after the current
epoch (while collecting: once the round's episodes are collected and saved); every completed
round stays, and ``--resume`` continues from the last one, reusing a round's saved data (the
rounds are seeded one by one, so a resumed run equals an uninterrupted one). ``curves.csv``'s
``in_control_agreement`` is the share of steps whose applied level was the expert's: the DART
share in round 0, the learner's agreement in the DAgger rounds.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from agents.dagger import NOMINAL_ESTIMATE_NAMES, WEIGHTS_FILE, FeatureBuilder, relu_mlp_logits, write_weights
from agents.stop_signals import StopRequest, TrainingStopped, stop_requests
from agents.tracking_estimator import ESTIMATOR_FILE, GruEstimator
from exo_harness.trace import write_text_atomic
from tools.dagger import net as N
from tools.dagger.collect import RoundData, collect_round, feature_builder, features_of, make_slots, train_walkers
from tools.dagger.config import DaggerConfig, last_env_seed, load_config
from tools.dagger.expert_state import EXPERT_STATE_NAMES
from tools.dagger.validate import choose, reference, validate_round, validation_walkers

REPO = Path(__file__).resolve().parents[2]
CURVE_COLUMNS = (
    "round",
    "samples",
    "train_loss",
    "agreement",
    "in_control_agreement",
    "val_e_pos_rms_deg",
    "val_n_force_switches",
    "val_energy_in_j",
    "val_score",
)


# ------------------------------------------------------------------------------ files
def _write_json(path: Path, data: Any) -> None:
    write_text_atomic(path, json.dumps(data, indent=1, ensure_ascii=False) + "\n")


def _save_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    tmp = path.with_name(f".{path.stem}.tmp.npz")
    with open(tmp, "wb") as f:
        np.savez(f, **arrays)
    os.replace(tmp, path)


def _load_round_data(path: Path) -> RoundData:
    with np.load(path, allow_pickle=False) as z:
        truth = z["true_state"] if "true_state" in z.files else None
        estimates = z["estimates"] if "estimates" in z.files else None
        return RoundData(
            z["obs"],
            z["noise"],
            z["labels"],
            z["applied"],
            z["starts"],
            int(z["n_episodes"]),
            true_state=truth,
            estimates=estimates,
        )


def portable_command(argv: list[str]) -> str:
    """The command line without machine paths: paths inside the repository relative to it, an
    output directory elsewhere as OUT_DIR, any other absolute path by its file name."""
    out = ["python", "-m", "tools.dagger.train"]
    for k, a in enumerate(argv):
        p = Path(a).expanduser()
        if p.is_absolute():
            try:
                a = str(p.resolve().relative_to(REPO))
            except ValueError:
                a = "OUT_DIR" if k > 0 and argv[k - 1] == "--out" else p.name
        out.append(a)
    return " ".join(out)


def policy_meta(cfg: DaggerConfig, builder: FeatureBuilder, names: tuple[str, ...], extra: dict[str, Any]) -> dict:
    """``policy.json``: what :class:`agents.dagger.DaggerController` needs to rebuild the features."""
    return {
        "format_version": 1,
        "observation_names": list(names),
        "env_kwargs": dict(cfg.env),
        "n_rails": builder.n_rails,
        "force_level_commands": builder.commands.tolist(),
        "memory_lags": list(builder.lags),
        **({"filter_time_constants": list(builder.filters)} if builder.filters else {}),
        **({"actuator_level_forces_n": builder.level_forces_n.tolist()} if builder.actuator_signal else {}),
        **({"estimator": _estimator_meta(builder.estimator)} if builder.estimator is not None else {}),
        **({"expert_state": True} if cfg.expert_state else {}),
        **({"nominal_estimator": {}} if cfg.nominal_estimate else {}),
        "net_arch": list(cfg.net_arch),
        "activation": "relu",
        "expert": cfg.expert,
        "expert_params": dict(cfg.expert_params),
        **extra,
    }


def previous_levels(raw_features: np.ndarray, builder: FeatureBuilder) -> np.ndarray:
    """Each sample's previous applied level: the argmax of its (unstandardised) one-hot
    ``level_prev1`` features."""
    i = builder.names.index("level_prev1:0")
    return np.asarray(raw_features[:, i : i + builder.n_levels]).argmax(axis=1).astype(np.int64)


def just_switched(raw_features: np.ndarray, builder: FeatureBuilder) -> np.ndarray:
    """Whether each sample's previous applied level was new (its one-hot ``level_prev1`` differs
    from ``level_prev2``, the level before): the samples of a level taken one period ago."""
    i1, i2 = builder.names.index("level_prev1:0"), builder.names.index("level_prev2:0")
    n = builder.n_levels
    return raw_features[:, i1 : i1 + n].argmax(axis=1) != raw_features[:, i2 : i2 + n].argmax(axis=1)


def _estimator_meta(est: GruEstimator) -> dict[str, Any]:
    return {"file": ESTIMATOR_FILE, "hidden": est.n_hidden, "inputs": est.n_inputs, "outputs": ["e_rad", "de_rad_s"]}


def write_policy(
    d: Path,
    layers: Any,
    stats: dict[str, Any],
    meta: dict[str, Any],
    hysteresis: float = 0.0,
    estimator: GruEstimator | None = None,
) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    if estimator is not None:
        estimator.save(d / ESTIMATOR_FILE)
    write_weights(d / WEIGHTS_FILE, layers)
    _write_json(d / "normalization.json", stats)
    _write_json(d / "policy.json", {**meta, "hysteresis_logits": float(hysteresis)})
    return d


def write_curves(out: Path, rounds: list[dict[str, Any]], ref: dict[str, Any], cfg: DaggerConfig) -> None:
    """``curves.csv`` (one row per round, the validation at h = 0: the first scenario's e_φ2,rms,
    the mean switches and energy, the score), ``validation.csv`` (every candidate) and
    ``curves.png``."""
    from exo_harness.trace import write_csv_atomic

    first = cfg.val_scenarios[0]
    rows = []
    for r in rounds:
        v0 = next(v for v in r["validation"] if v["hysteresis"] == min(cfg.val_hysteresis))
        rows.append(
            [
                r["round"],
                r["samples"],
                r["train_loss"],
                r["agreement"],
                r["in_control_agreement"],
                v0[f"{first}:e_pos_rms_deg"],
                v0["n_force_switches"],
                v0["energy_in_j"],
                v0["score"],
            ]
        )
    write_csv_atomic(out / "curves.csv", list(CURVE_COLUMNS), rows)
    cand = [v for r in rounds for v in r["validation"]]
    if cand:
        cols = list(cand[0])
        write_csv_atomic(out / "validation.csv", cols, [[v[c] for c in cols] for v in cand])
    plot_curves(out / "curves.png", rounds, ref, cfg)


def plot_curves(path: Path, rounds: list[dict[str, Any]], ref: dict[str, Any], cfg: DaggerConfig) -> Path:
    from exo_harness.figures import finish_figure, pyplot

    plt = pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    x = [r["round"] for r in rounds]
    ax[0].plot(x, [r["train_loss"] for r in rounds], "o-", label="train loss [nats]")
    ax[0].plot(x, [r["agreement"] for r in rounds], "s-", label="agreement (aggregate)")
    ax[0].plot(x, [r["in_control_agreement"] for r in rounds], "^-", label="agreement (in control)")
    ax[0].set_xlabel("round")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    h0 = min(cfg.val_hysteresis)
    for k, s in enumerate(cfg.val_scenarios):
        ys = [next(v for v in r["validation"] if v["hysteresis"] == h0)[f"{s}:e_pos_rms_deg"] for r in rounds]
        ax[1].plot(x, ys, "o-", color=f"C{k}", label=f"dagger, {s}")
        ax[1].axhline(ref[s]["e_pos_rms_deg"], color=f"C{k}", ls="--", lw=1, label=f"mpc-long, {s}")
    ax[1].set_xlabel("round")
    ax[1].set_ylabel("e_φ2,rms [deg] (validation, h = 0)")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3)
    for h in cfg.val_hysteresis:
        ys = [next(v for v in r["validation"] if v["hysteresis"] == h) for r in rounds]
        ax[2].plot([v["n_force_switches"] for v in ys], [v["score"] for v in ys], "o-", label=f"h = {h:g}")
    ax[2].set_xlabel("n_F,sw (validation mean)")
    ax[2].set_ylabel("score: e_φ2,rms / mpc-long's")
    ax[2].legend(fontsize=8)
    ax[2].grid(alpha=0.3)
    return finish_figure(fig, path, "dagger: training rounds (validation walkers)")


def provenance(cfg: DaggerConfig, chosen: dict[str, Any], command: str) -> dict[str, Any]:
    """The record docs/PROTOCOL.md asks for: trained on the train walkers, chosen on validation."""
    return {
        "source": f"this project: {command} (seed {cfg.seed}); DAgger imitation of {cfg.expert}",
        "tuned_on": {
            "gaits": train_walkers(cfg),
            "seeds": [[cfg.env_seed_base, last_env_seed(cfg)]],
            "note": "training episodes on the train walkers (scenarios "
            + ", ".join(f"{s} ×{n}" for s, n in cfg.scenarios.items())
            + "); each environment seeded once per round",
        },
        "selected_on": {
            "gaits": validation_walkers(cfg),
            "seeds": [[min(cfg.val_seeds), max(cfg.val_seeds)]],
            "note": f"round {chosen['round']} and hysteresis {chosen['hysteresis']:g} logits among "
            f"{cfg.n_rounds} rounds × h in {list(cfg.val_hysteresis)}, by the rule of tools/dagger/validate.py "
            f"(the lowest mean e_phi2,rms relative to {cfg.expert} over the scenarios "
            f"{', '.join(cfg.val_scenarios)}{penalty_text(cfg)}, ties within {cfg.tie_tolerance:.0%} to the "
            f"fewest switches): score {chosen['score']:.3f}"
            + (f", rule score {chosen['rule_score']:.3f}" if penalty_text(cfg) else ""),
        },
    }


def penalty_text(cfg: DaggerConfig) -> str:
    """The rule's penalties in words ("" without any)."""
    parts = []
    if cfg.val_switch_penalty > 0:
        parts.append(
            f"{cfg.val_switch_penalty:g} per mean force switch beyond {cfg.val_switch_allowance:g} above the expert's"
        )
    if cfg.val_energy_penalty > 0:
        parts.append(
            f"{cfg.val_energy_penalty:g} per J of E_in beyond {cfg.val_energy_allowance:g} J above the expert's"
        )
    return f", plus {' and '.join(parts)}" if parts else ""


# ------------------------------------------------------------------------------ the run
def _check_out(out: Path, cfg: DaggerConfig, resume: bool, overwrite: bool) -> None:
    if not out.exists() or not any(out.iterdir()):
        return
    if overwrite:
        shutil.rmtree(out)
        return
    if not resume:
        raise FileExistsError(f"{out} is not empty: pass --resume to continue its run or --overwrite to replace it")
    saved = out / "config.yaml"
    if not saved.is_file() or saved.read_text() != cfg.as_yaml():
        raise ValueError(f"{out}: --resume needs the run's own configuration ({saved} differs or is missing)")


def train(
    config: str | Path | DaggerConfig,
    out: str | Path,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    command: str = "",
) -> Path:
    """Run the configuration into ``out`` (module docstring); returns ``out``."""
    import torch

    say = print if progress else (lambda *_a, **_k: None)
    t_start = time.perf_counter()
    cpu_start = time.process_time()
    cfg = config if isinstance(config, DaggerConfig) else load_config(config)
    out = Path(out)
    _check_out(out, cfg, resume, overwrite)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(cfg.as_yaml())
    command = command or "python -m tools.dagger.train --config CONFIG --out OUT_DIR"
    (out / "command.txt").write_text(command + "\n")
    torch.set_num_threads(int(cfg.torch_threads))
    say(
        f"dagger: {cfg.n_rounds} rounds ({cfg.round0_episodes} expert episodes, then {cfg.dagger_rounds} × "
        f"{cfg.dagger_episodes} with the learner in control) -> {out}",
        flush=True,
    )
    slots = make_slots(cfg, say)
    d0 = slots[0].env.describe()
    names = tuple(d0.observation_names)
    builder = feature_builder(cfg, d0)
    estimator: GruEstimator | None = None
    if cfg.estimator_hidden and (out / ESTIMATOR_FILE).is_file():  # fitted before an interruption
        estimator = GruEstimator.load(out / ESTIMATOR_FILE)
        builder = _with_estimator(cfg, slots, estimator)

    ref_path = out / "validation_reference.json"
    if ref_path.is_file():
        ref = json.loads(ref_path.read_text())
    else:
        t0 = time.perf_counter()
        say(f"  {cfg.expert} on the validation walkers {validation_walkers(cfg)}, seeds {list(cfg.val_seeds)} ...")
        ref = reference(cfg)
        _write_json(ref_path, ref)
        say(
            "  "
            + ", ".join(f"{s}: {m['e_pos_rms_deg']:.3f}° / {m['n_force_switches']:.1f} sw" for s, m in ref.items())
            + f" ({time.perf_counter() - t0:.0f} s)"
        )

    # the policy's inputs: with an estimator (fitted after round 0's collection) its outputs too
    n_features = builder.n_features + (2 + cfg.estimator_hidden if cfg.estimator_hidden and estimator is None else 0)
    n_features += len(EXPERT_STATE_NAMES) if cfg.expert_state else 0
    n_features += len(NOMINAL_ESTIMATE_NAMES) if cfg.nominal_estimate else 0
    net = N.build(n_features, tuple(cfg.net_arch), builder.n_levels, cfg.seed)
    opt = torch.optim.Adam(net.parameters(), lr=float(cfg.learning_rate))
    gen = torch.Generator().manual_seed(int(cfg.seed))
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    prevs: list[np.ndarray] = []  # each sample's previous applied level (the switch term's)
    fresh: list[np.ndarray] = []  # whether that level was taken one period before (its weight)
    stats: dict[str, Any] | None = None
    mean = inv_std = None
    rounds: list[dict[str, Any]] = []
    meta = policy_meta(cfg, builder, names, {})
    trained_here = False  # the network holds the last round's training (else: read its trainer.pt)
    with stop_requests("dagger training") as stop:
        for r in range(cfg.n_rounds):
            rd = out / "rounds" / f"round_{r:02d}"
            rd.mkdir(parents=True, exist_ok=True)
            done = rd / "round.json"
            if done.is_file():  # a completed round of a resumed run: its data and (for the last) its trainer
                data = _load_round_data(rd / "data.npz")
                record = json.loads(done.read_text())
                rounds.append(record)
                if r == 0:
                    stats = json.loads((rd / "normalization.json").read_text())
                    mean, inv_std = np.asarray(stats["mean"]), 1.0 / np.asarray(stats["std"])
                raw = features_of(data, builder)
                xs.append(((raw - mean) * inv_std).astype(np.float32))
                ys.append(data.labels)
                prevs.append(previous_levels(raw, builder))
                fresh.append(just_switched(raw, builder))
                say(f"round {r}: complete in {out} (resumed), {record['samples']} samples in the aggregate")
                continue
            if r > 0 and not trained_here:  # continue from the last completed round's trainer
                ckpt = out / "rounds" / f"round_{r - 1:02d}" / "trainer.pt"
                if not ckpt.is_file():
                    raise ValueError(f"{out}: round {r - 1} has no trainer.pt to continue from")
                state = torch.load(ckpt, weights_only=True)
                net.load_state_dict(state["net"])
                opt.load_state_dict(state["optimizer"])
                gen.set_state(state["generator"])
                trained_here = True
            say(f"round {r}: {'expert (DART) in control' if r == 0 else 'learner in control, expert labelling'}")
            if (rd / "data.npz").is_file():  # collected before an interruption
                data = _load_round_data(rd / "data.npz")
                data.features = features_of(data, builder)
                say(f"  {len(data)} samples collected before (data.npz)")
            else:
                learner = None
                if r > 0:
                    layers = N.layers_of(net)

                    def learner(f: np.ndarray, layers=layers, m=mean, s=inv_std) -> np.ndarray:
                        return relu_mlp_logits(layers, ((f - m) * s).astype(np.float32))

                data = collect_round(cfg, slots, r, learner, say)
                _save_npz(rd / "data.npz", {**data.arrays(), "n_episodes": np.array(data.n_episodes)})
            _stop_if(stop, out)
            if r == 0 and cfg.estimator_hidden and estimator is None:
                estimator = _fit_estimator(cfg, data, builder, out, say, lambda: stop.requested)
                _stop_if(stop, out)
                builder = _with_estimator(cfg, slots, estimator)
                meta = policy_meta(cfg, builder, names, {})
                data.features = features_of(data, builder)
            if r == 0:
                f = data.features.astype(np.float64)
                std = f.std(axis=0)
                std[std < 1e-8] = 1.0  # a constant feature (an unused level, a fixed flag) is left unscaled
                names_f = list(builder.names) + (list(EXPERT_STATE_NAMES) if cfg.expert_state else [])
                names_f += list(NOMINAL_ESTIMATE_NAMES) if cfg.nominal_estimate else []
                stats = {"feature_names": names_f, "mean": f.mean(axis=0).tolist(), "std": std.tolist()}
                mean, inv_std = f.mean(axis=0), 1.0 / std
            xs.append(((data.features - mean) * inv_std).astype(np.float32))
            ys.append(data.labels)
            prevs.append(previous_levels(data.features, builder))
            fresh.append(just_switched(data.features, builder))
            x, y = np.concatenate(xs), np.concatenate(ys)
            t0 = time.perf_counter()

            def on_epoch(epoch: int, loss: float, t0=t0, r=r) -> None:
                say(f"  epoch {epoch + 1}/{cfg.epochs}: loss {loss:.4f} ({time.perf_counter() - t0:.0f} s)", flush=True)

            loss = N.fit(
                net,
                opt,
                x,
                y,
                cfg.epochs,
                cfg.batch_size,
                gen,
                on_epoch,
                lambda: stop.requested,
                previous=np.concatenate(prevs),
                switch_penalty=cfg.switch_penalty,
                switch_weights=1.0 + cfg.switch_fresh_weight * np.concatenate(fresh)
                if cfg.switch_fresh_weight
                else None,
            )
            trained_here = True
            _stop_if(stop, out)
            agree = N.agreement(net, x, y)
            fit_s = time.perf_counter() - t0
            write_policy(rd, N.layers_of(net), stats, {**meta, "round": r}, estimator=builder.estimator)
            torch.save(
                {"net": net.state_dict(), "optimizer": opt.state_dict(), "generator": gen.get_state()},
                rd / "trainer.pt",
            )
            say(f"  {len(y)} samples, loss {loss:.4f}, agreement {agree:.1%} ({fit_s:.0f} s)")
            val = validate_round(cfg, rd, r, ref, say)
            record = {
                "round": r,
                "samples": int(len(y)),
                "round_samples": int(len(data)),
                "episodes": int(data.n_episodes),
                "terminated_episodes": int(data.n_terminated),
                "train_loss": float(loss),
                "agreement": float(agree),
                "in_control_agreement": float(data.agreement),
                "collect_wall_s": round(float(data.wall_s), 2),
                "fit_wall_s": round(fit_s, 2),
                "validation": val,
            }
            _write_json(done, record)
            rounds.append(record)
            write_curves(out, rounds, ref, cfg)
            _stop_if(stop, out)

    candidates = [v for rec in rounds for v in rec["validation"]]
    chosen = dict(choose(candidates, cfg.tie_tolerance))
    src = out / "rounds" / f"round_{chosen['round']:02d}"
    for name in (WEIGHTS_FILE, "normalization.json") + ((ESTIMATOR_FILE,) if estimator is not None else ()):
        shutil.copyfile(src / name, out / name)
    wall, cpu = time.perf_counter() - t_start, time.process_time() - cpu_start
    final_meta = json.loads((src / "policy.json").read_text())
    final_meta.update(
        hysteresis_logits=float(chosen["hysteresis"]),
        samples=int(rounds[chosen["round"]]["samples"]),
        wall_time_s=round(wall, 1),
        cpu_time_s=round(cpu, 1),
    )
    _write_json(out / "policy.json", final_meta)
    _write_json(
        out / "choice.json",
        {
            "rule": "among the candidates without an early-ended validation run (all if none is), the lowest score "
            f"(mean over the validation scenarios of e_phi2,rms / the expert's on the same runs{penalty_text(cfg)}); "
            f"scores within {cfg.tie_tolerance:.0%} of the lowest tied, the fewest mean n_F,sw among them, "
            "then the earlier round, then the smaller hysteresis",
            "walkers": validation_walkers(cfg),
            "seeds": list(cfg.val_seeds),
            "scenarios": list(cfg.val_scenarios),
            "reference": ref,
            "chosen": chosen,
            "candidates": candidates,
        },
    )
    _write_json(out / "provenance.json", provenance(cfg, chosen, command))
    say(
        f"chosen: round {chosen['round']}, hysteresis {chosen['hysteresis']:g} (score {chosen['score']:.3f} × "
        f"{cfg.expert}, {chosen['n_force_switches']:.1f} switches); {wall:.0f} s wall, {cpu:.0f} s CPU -> {out}"
    )
    return out


def _with_estimator(cfg: DaggerConfig, slots: list[Any], estimator: GruEstimator) -> FeatureBuilder:
    """Every slot's feature builder rebuilt with its own copy of ``estimator`` (its hidden state
    is the slot's); returns a builder of the same kind for the rebuilt features."""
    for s in slots:
        s.builder = feature_builder(cfg, s.env.describe(), GruEstimator(estimator.arrays))
    return feature_builder(cfg, slots[0].env.describe(), GruEstimator(estimator.arrays))


def _fit_estimator(
    cfg: DaggerConfig, data: RoundData, builder: FeatureBuilder, out: Path, say: Any, should_stop: Any
) -> GruEstimator:
    """The tracking-error estimator fitted on round 0's episodes (``tools/dagger/estimator.py``),
    written to ``out`` with its record (``estimator.json``)."""
    from tools.dagger.estimator import estimator_sequences, fit_estimator

    xs, ys = estimator_sequences(data, builder)
    say(f"  the tracking-error estimator: GRU({cfg.estimator_hidden}) on {len(xs)} episodes of round 0")
    est, record = fit_estimator(
        xs,
        ys,
        cfg.estimator_hidden,
        cfg.estimator_epochs,
        cfg.estimator_learning_rate,
        cfg.estimator_batch_episodes,
        cfg.seed,
        say,
        should_stop,
    )
    est.save(out / ESTIMATOR_FILE)
    _write_json(out / "estimator.json", record)
    return est


def _stop_if(stop: StopRequest, out: Path) -> None:
    if stop.requested:
        raise TrainingStopped(
            stop.signum or 2,
            f"stopped by {stop.name}: completed rounds are in {out / 'rounds'}; continue with --resume",
        )


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(prog="python -m tools.dagger.train", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default="configs/dagger.yaml", help="the run's configuration (YAML)")
    p.add_argument("--out", required=True, help="run directory (rounds, curves, the chosen policy)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last complete round")
    p.add_argument("--overwrite", action="store_true", help="replace a non-empty --out")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    args = p.parse_args(argv)
    try:
        train(args.config, args.out, args.resume, args.overwrite, not args.quiet, portable_command(argv))
    except TrainingStopped as exc:
        print(exc, file=sys.stderr)
        return 130
    except (ValueError, FileExistsError, FileNotFoundError) as exc:
        print(f"dagger training: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
