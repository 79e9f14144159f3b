"""The choice of a shipped policy's switching restraint on the validation walkers.

    python -m tools.dagger.restraint --config configs/dagger_noise.yaml --policy agents/policies/dagger \\
        --seeds 110 111 112 113 114 115 --out DIR

The policy's network stays as trained; what is chosen here is how its logits become a decision
(``agents.dagger``): the hysteresis h and the dwell restraint (D periods, h_D logits: a level
applied for D periods or fewer since the switch to it is kept unless another wins by more
than h_D). Every candidate of the grid (``--hysteresis`` × (no dwell, then ``--dwell-periods`` ×
``--dwell-hysteresis``)) runs on the configuration's validation walkers and scenarios with
``--seeds`` (use seeds no choice has used; below the evaluation seeds), and the configuration's
expert (``mpc-long``) once on the same runs.

**The rule** (fixed before the grid ran): among the candidates with no early-ended run whose
mean nominal n_F,sw is at most the expert's nominal mean + ``--switch-margin`` (2: the
learned-controller target's 20 switches against ``mpc-long``'s ≈ 18), the lowest rule score
(:func:`tools.dagger.validate.rule_score`, the configuration's penalties); rule scores within
the configuration's tie tolerance tie, the fewest mean n_F,sw winning. If no candidate meets the
switch bound, the one with the fewest nominal switches. ``restraint.csv``, ``restraint.json``,
``restraint.md`` and ``restraint.png`` (rule score against nominal switches) go to ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from exo_harness.harness import run_many
from tools.dagger.config import EVALUATION_SEED_FLOOR, DaggerConfig, load_config
from tools.dagger.validate import (
    CONTROLLER,
    candidate_row,
    rule_score,
    scenario_means,
    validation_specs,
    validation_walkers,
)


def evaluate_many(
    cfg: DaggerConfig, candidates: Sequence[tuple[str, str, Mapping[str, Any]]], jobs: int
) -> dict[str, dict[str, dict[str, float]]]:
    """Per candidate (label, controller, parameters) and validation scenario: the means of
    :data:`~tools.dagger.validate.METRICS` over walkers × seeds, ``runs`` and ``terminated``
    counted; every run of every candidate in one parallel batch."""
    per = [(label, validation_specs(cfg, controller, params, label)) for label, controller, params in candidates]
    outcomes = run_many([spec for _, specs in per for spec in specs], jobs=jobs, progress=_progress)
    records = iter(o.record for o in outcomes)
    return {label: scenario_means(specs, [next(records) for _ in specs]) for label, specs in per}


def _progress(done: int, total: int, _outcome: Any, elapsed_s: float) -> None:
    if done == 1 or done % 100 == 0 or done == total:
        print(f"  {done}/{total} runs ({elapsed_s:.0f} s)", flush=True)


def grid(hysteresis: Sequence[float], periods: Sequence[int], dwell_h: Sequence[float]) -> list[dict[str, Any]]:
    """The candidates' decision settings: each h without a dwell restraint, then with each (D, h_D)."""
    out = []
    for h in hysteresis:
        out.append({"hysteresis": float(h), "dwell_periods": 0, "dwell_hysteresis": 0.0})
        out += [
            {"hysteresis": float(h), "dwell_periods": int(d), "dwell_hysteresis": float(hd)}
            for d in periods
            for hd in dwell_h
            if hd > h
        ]
    return out


def choose_restraint(rows: Sequence[Mapping[str, Any]], ref_nominal_switches: float, margin: float, tie: float):
    """The rule of this module's docstring."""
    ok = [r for r in rows if not r["terminated"]] or list(rows)
    within = [r for r in ok if r["nominal:n_force_switches"] <= ref_nominal_switches + margin]
    if not within:
        return min(ok, key=lambda r: r["nominal:n_force_switches"])
    best = min(r["rule_score"] for r in within)
    tied = [r for r in within if r["rule_score"] <= best * (1.0 + tie)]
    return min(tied, key=lambda r: (r["n_force_switches"], r["dwell_periods"], r["dwell_hysteresis"]))


def study(
    cfg: DaggerConfig,
    policy: Path,
    settings: Sequence[Mapping[str, Any]],
    margin: float,
    jobs: int,
    say: Callable[[str], None] = print,
) -> dict[str, Any]:
    """The expert's numbers, one row per candidate setting, and the chosen one."""
    t0 = time.perf_counter()
    candidates = [("expert", cfg.expert, dict(cfg.expert_params))]
    candidates += [(f"c{i}", CONTROLLER, {"policy_dir": str(policy), **s}) for i, s in enumerate(settings)]
    say(f"{len(settings)} candidate(s) and {cfg.expert} on {len(validation_walkers(cfg))} validation walkers")
    metrics = evaluate_many(cfg, candidates, jobs)
    ref = metrics.pop("expert")
    rows = []
    for i, s in enumerate(settings):
        row = {**candidate_row(-1, s["hysteresis"], metrics[f"c{i}"], ref), **s}
        row["rule_score"] = rule_score(row, cfg)
        rows.append(row)
    chosen = choose_restraint(rows, ref["nominal"]["n_force_switches"], margin, cfg.tie_tolerance)
    return {
        "policy": str(policy),
        "walkers": validation_walkers(cfg),
        "seeds": list(cfg.val_seeds),
        "scenarios": list(cfg.val_scenarios),
        "switch_margin": margin,
        "reference": ref,
        "rows": rows,
        "chosen": chosen,
        "wall_s": round(time.perf_counter() - t0, 1),
    }


def table(doc: Mapping[str, Any]) -> str:
    """Markdown: the expert's row, then every candidate (the chosen one in bold)."""
    scen = doc["scenarios"]
    head = ["h", "D", "h_D", "rule score", "score", *(f"{s} e_φ2,rms [°]" for s in scen)]
    head += ["nominal n_F,sw", "n_F,sw", "E_in [J]", "ended"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    ref = doc["reference"]
    mean = lambda key: sum(ref[s][key] for s in scen) / len(scen)  # noqa: E731
    lines.append(
        "| mpc-long | – | – | 1.000 | 1.000 | "
        + " | ".join(f"{ref[s]['e_pos_rms_deg']:.3f}" for s in scen)
        + f" | {ref['nominal']['n_force_switches']:.1f} | {mean('n_force_switches'):.1f} | "
        + f"{mean('energy_in_j'):.1f} | {sum(int(ref[s]['terminated']) for s in scen)} |"
    )
    for r in doc["rows"]:
        cells = [
            f"{r['hysteresis']:g}",
            str(r["dwell_periods"]),
            f"{r['dwell_hysteresis']:g}",
            f"{r['rule_score']:.3f}",
            f"{r['score']:.3f}",
            *(f"{r[f'{s}:e_pos_rms_deg']:.3f}" for s in scen),
            f"{r['nominal:n_force_switches']:.1f}",
            f"{r['n_force_switches']:.1f}",
            f"{r['energy_in_j']:.1f}",
            str(r["terminated"]),
        ]
        if r == doc["chosen"]:
            cells = [f"**{c}**" for c in cells]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(doc: Mapping[str, Any], path: Path) -> None:
    """Rule score against nominal switches, one point per candidate, the bound as a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for d in sorted({r["dwell_periods"] for r in doc["rows"]}):
        rs = [r for r in doc["rows"] if r["dwell_periods"] == d]
        ax.scatter(
            [r["nominal:n_force_switches"] for r in rs],
            [r["rule_score"] for r in rs],
            label=f"D = {d}" if d else "no dwell",
        )
    c = doc["chosen"]
    ax.scatter([c["nominal:n_force_switches"]], [c["rule_score"]], s=160, facecolors="none", edgecolors="k")
    ax.axvline(doc["reference"]["nominal"]["n_force_switches"] + doc["switch_margin"], color="k", ls="--", lw=1)
    ax.set_xlabel("nominal n_F,sw per cycle (validation walkers)")
    ax.set_ylabel("rule score (× mpc-long)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.dagger.restraint", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True, help="walkers, scenarios, expert and the rule's penalties")
    p.add_argument("--policy", required=True, type=Path, help="the policy directory (its network as trained)")
    p.add_argument("--seeds", type=int, nargs="+", required=True, help="validation seeds (below 1000)")
    p.add_argument("--hysteresis", type=float, nargs="+", default=[0.0, 0.5], help="h [logits]")
    p.add_argument("--dwell-periods", type=int, nargs="+", default=[1, 2, 3], help="D [periods]")
    p.add_argument("--dwell-hysteresis", type=float, nargs="+", default=[0.5, 1.0, 2.0, 4.0], help="h_D [logits]")
    p.add_argument("--switch-margin", type=float, default=2.0, help="nominal switches allowed beyond the expert's")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: every CPU)")
    p.add_argument("--out", required=True, type=Path)
    args = p.parse_args(argv)
    cfg = dataclasses.replace(load_config(args.config), val_seeds=tuple(args.seeds))
    if max(cfg.val_seeds) >= EVALUATION_SEED_FLOOR or min(cfg.val_seeds) < 0:
        p.error(f"seeds must lie in [0, {EVALUATION_SEED_FLOOR})")
    if "nominal" not in cfg.val_scenarios:
        p.error("the rule reads the nominal scenario: the configuration's validation scenarios lack it")
    settings = grid(args.hysteresis, args.dwell_periods, args.dwell_hysteresis)
    doc = study(cfg, args.policy, settings, args.switch_margin, args.jobs)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "restraint.json").write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    from exo_harness.trace import write_csv_atomic

    cols = list(doc["rows"][0])
    write_csv_atomic(args.out / "restraint.csv", cols, [[r[c] for c in cols] for r in doc["rows"]])
    (args.out / "restraint.md").write_text(table(doc))
    figure(doc, args.out / "restraint.png")
    print(table(doc), end="")
    c = doc["chosen"]
    print(
        f"chosen: h = {c['hysteresis']:g}, D = {c['dwell_periods']}, h_D = {c['dwell_hysteresis']:g} "
        f"({doc['wall_s']:.0f} s)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
