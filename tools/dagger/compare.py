"""Policies side by side on the validation walkers: the choice among DAgger variants.

    python -m tools.dagger.compare --config CONFIG --seeds 103 104 ... --policy NAME=DIR ... --out DIR

Each policy directory (a run's chosen policy or a shipped one) runs with its own
``hysteresis_logits`` on the configuration's validation walkers and scenarios with the given
seeds (below the evaluation seeds; use seeds no run chose anything on), and ``mpc-long`` once on
the same runs. Every policy gets the row of :func:`tools.dagger.validate.candidate_row` and
the configuration's rule score (:func:`tools.dagger.validate.rule_score`); ``compare.csv``,
``compare.json`` and ``compare.md`` (a Markdown table, the lowest rule score in bold) go to
``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path
from typing import Any

from tools.dagger.config import EVALUATION_SEED_FLOOR, DaggerConfig, load_config
from tools.dagger.validate import (
    CONTROLLER,
    EXPERT_STATE_CONTROLLER,
    candidate_row,
    evaluate,
    reference,
    rule_score,
    validation_walkers,
)


def compare(cfg: DaggerConfig, policies: dict[str, Path], progress: Any = print) -> dict[str, Any]:
    """The reference and one row per policy (``name``, ``wall_s`` added) on ``cfg``'s validation runs."""
    if max(cfg.val_seeds) >= EVALUATION_SEED_FLOOR:
        raise ValueError(f"seeds must stay below {EVALUATION_SEED_FLOOR}")
    t0 = time.perf_counter()
    ref = reference(cfg)
    progress(f"  {cfg.expert}: {time.perf_counter() - t0:.0f} s")
    rows = []
    for name, d in policies.items():
        t0 = time.perf_counter()
        meta = json.loads((Path(d) / "policy.json").read_text())
        h = float(meta.get("hysteresis_logits", 0.0))
        controller = EXPERT_STATE_CONTROLLER if meta.get("expert_state") else CONTROLLER
        m = evaluate(cfg, controller, {"policy_dir": str(d)}, name)
        row = {"name": name, **candidate_row(-1, h, m, ref)}
        row["rule_score"] = rule_score(row, cfg)
        row["wall_s"] = round(time.perf_counter() - t0, 1)
        rows.append(row)
        progress(
            f"  {name}: score {row['score']:.3f}, rule {row['rule_score']:.3f}, {row['n_force_switches']:.1f} sw "
            f"({row['d_switches']:+.1f}), E_in {row['energy_in_j']:.1f} J ({row['d_energy_j']:+.1f}), "
            f"{row['terminated']} ended early ({row['wall_s']:.0f} s)"
        )
    return {
        "walkers": validation_walkers(cfg),
        "seeds": list(cfg.val_seeds),
        "scenarios": list(cfg.val_scenarios),
        "reference": ref,
        "rows": rows,
    }


def table(doc: dict[str, Any]) -> str:
    """The comparison as Markdown: per policy the rule score, the score, each scenario's
    e_φ2,rms, the mean n_F,sw and E_in; the expert's row first; the lowest rule score in bold."""
    scen = doc["scenarios"]
    head = ["policy", "h", "rule score", "score", *(f"{s} e_φ2,rms [°]" for s in scen), "n_F,sw", "E_in [J]", "ended"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    ref = doc["reference"]
    lines.append(
        "| mpc-long | – | 1.000 | 1.000 | "
        + " | ".join(f"{ref[s]['e_pos_rms_deg']:.3f}" for s in scen)
        + f" | {sum(ref[s]['n_force_switches'] for s in scen) / len(scen):.1f}"
        + f" | {sum(ref[s]['energy_in_j'] for s in scen) / len(scen):.1f} | "
        + str(sum(int(ref[s]["terminated"]) for s in scen))
        + " |"
    )
    best = min((r for r in doc["rows"] if not r["terminated"]), key=lambda r: r["rule_score"], default=None)
    for r in doc["rows"]:
        cells = [
            r["name"],
            f"{r['hysteresis']:g}",
            f"{r['rule_score']:.3f}",
            f"{r['score']:.3f}",
            *(f"{r[f'{s}:e_pos_rms_deg']:.3f}" for s in scen),
            f"{r['n_force_switches']:.1f}",
            f"{r['energy_in_j']:.1f}",
            str(r["terminated"]),
        ]
        if r is best:
            cells = [f"**{c}**" for c in cells]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.dagger.compare", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True, help="walkers, scenarios and the rule's penalties (validation section)")
    p.add_argument("--seeds", type=int, nargs="+", required=True, help="validation seeds (below 1000)")
    p.add_argument("--policy", action="append", required=True, help="NAME=DIR, repeated")
    p.add_argument("--out", required=True, help="directory for compare.csv / .json / .md")
    args = p.parse_args(argv)
    cfg = dataclasses.replace(load_config(args.config), val_seeds=tuple(args.seeds))
    if max(cfg.val_seeds) >= EVALUATION_SEED_FLOOR or min(cfg.val_seeds) < 0:
        p.error(f"seeds must lie in [0, {EVALUATION_SEED_FLOOR})")
    policies = {}
    for item in args.policy:
        name, sep, d = item.partition("=")
        if not sep or not name or not d:
            p.error(f"--policy takes NAME=DIR, got {item!r}")
        policies[name] = Path(d)
    doc = compare(cfg, policies)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "compare.json").write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    from exo_harness.trace import write_csv_atomic

    cols = list(doc["rows"][0])
    write_csv_atomic(out / "compare.csv", cols, [[r[c] for c in cols] for r in doc["rows"]])
    (out / "compare.md").write_text(table(doc))
    print(table(doc), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
