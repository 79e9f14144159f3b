"""Validation of DAgger candidates on the validation walkers, and the rule that chooses one.

A candidate is a round's policy directory with a hysteresis h [logits]. It runs through the
harness as any controller does (``exo_harness.harness.run_one``: a fresh environment and
controller per run, the scenario's environment on the walker, seeds below the evaluation
seeds), and so does ``mpc-long`` once on the same runs: its e_φ2,rms is the reference.

**The rule** (fixed before training): a candidate's score is the mean over the validation
scenarios of its e_φ2,rms divided by ``mpc-long``'s on the same walkers and seeds (each
scenario's error over its walker × seed runs); only candidates none of whose validation runs
ended early compete (all of them if every candidate has such a run); the lowest score wins,
and candidates within ``tie_tolerance`` (relative) of the lowest are tied, the one with the
fewest force switches n_F,sw (mean over every run) among them winning (then the earlier round,
then the smaller h).

With the configuration's penalties (``validation.switch_penalty`` …, all 0 by default) the
rule ranks by the **rule score** instead: the score plus ``switch_penalty`` × max(0, Δn_F,sw −
``switch_allowance``) plus ``energy_penalty`` × max(0, ΔE_in − ``energy_allowance``), Δ the
candidate's mean over the scenarios minus the expert's on the same runs; the rest is the same.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_harness.harness import RunSpec, run_one
from exo_harness.knee_exo import SCENARIOS
from tools.dagger.collect import walkers_of
from tools.dagger.config import DaggerConfig

CONTROLLER = "agents.dagger:DaggerController"  # by import path: found whether or not a policy is shipped
# the experiment with mpc-long's estimate among the features (tools/dagger/expert_state.py)
EXPERT_STATE_CONTROLLER = "tools.dagger.expert_state:ExpertStateDagger"


def controller_of(cfg: DaggerConfig) -> str:
    """The controller that runs a policy of this configuration."""
    return EXPERT_STATE_CONTROLLER if cfg.expert_state else CONTROLLER


METRICS = ("e_pos_rms_deg", "e_vel_rms_rad_s", "energy_in_j", "n_force_switches", "max_abs_pos_err_deg")


def validation_walkers(cfg: DaggerConfig) -> list[str]:
    """The validation walkers: the split, or the named subset of it."""
    return walkers_of(cfg.val_walkers, cfg.val_walker_names, "validation.walker_names")


def validation_specs(
    cfg: DaggerConfig, controller: str, params: Mapping[str, Any], label: str = "", **spec_options: Any
) -> list[RunSpec]:
    """The validation runs of one controller: scenarios × walkers × seeds, in that order."""
    return [
        RunSpec(
            controller,
            SCENARIOS[scenario],
            int(seed),
            gait=walker,
            controller_params=dict(params),
            keep_trace=False,
            label=label,
            **spec_options,
        )
        for scenario in cfg.val_scenarios
        for walker in validation_walkers(cfg)
        for seed in cfg.val_seeds
    ]


def scenario_means(specs: Sequence[RunSpec], records: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    """Per scenario: the means of :data:`METRICS` over its runs, ``runs`` and ``terminated`` counted."""
    by: dict[str, list[Mapping[str, Any]]] = {}
    for spec, rec in zip(specs, records, strict=True):
        by.setdefault(spec.scenario.name, []).append(rec)
    out: dict[str, dict[str, float]] = {}
    for scenario, recs in by.items():
        out[scenario] = {k: float(np.mean([r["metrics"][k] for r in recs])) for k in METRICS}
        out[scenario].update(runs=len(recs), terminated=sum(bool(r["terminated_by"]) for r in recs))
    return out


def evaluate(
    cfg: DaggerConfig, controller: str, params: Mapping[str, Any], label: str = ""
) -> dict[str, dict[str, float]]:
    """Per validation scenario: the means of :data:`METRICS` over walkers × seeds (``runs`` and
    ``terminated`` counted)."""
    # nothing to compile in the numpy policy; mpc-long is compiled already
    specs = validation_specs(cfg, controller, params, label, warmup_acts=0)
    return scenario_means(specs, [run_one(spec).record for spec in specs])


def reference(cfg: DaggerConfig) -> dict[str, dict[str, float]]:
    """The expert's validation numbers (``mpc-long`` with the run's expert parameters)."""
    return evaluate(cfg, cfg.expert, cfg.expert_params)


def candidate_row(
    round_: int, h: float, metrics: Mapping[str, Mapping[str, float]], ref: Mapping[str, Mapping[str, float]]
) -> dict[str, Any]:
    """One candidate's row: its score, mean switches and energy, and each scenario's numbers."""
    ratios = [metrics[s]["e_pos_rms_deg"] / ref[s]["e_pos_rms_deg"] for s in metrics]
    row: dict[str, Any] = {
        "round": round_,
        "hysteresis": h,
        "score": float(np.mean(ratios)),
        "n_force_switches": float(np.mean([m["n_force_switches"] for m in metrics.values()])),
        "energy_in_j": float(np.mean([m["energy_in_j"] for m in metrics.values()])),
        "terminated": int(sum(m["terminated"] for m in metrics.values())),
    }
    row["d_switches"] = row["n_force_switches"] - float(np.mean([ref[s]["n_force_switches"] for s in metrics]))
    row["d_energy_j"] = row["energy_in_j"] - float(np.mean([ref[s]["energy_in_j"] for s in metrics]))
    for s, m in metrics.items():
        for k in METRICS:
            row[f"{s}:{k}"] = m[k]
    return row


def rule_score(row: Mapping[str, Any], cfg: DaggerConfig) -> float:
    """The score with the configuration's switch and energy penalties (module docstring)."""
    over_sw = max(0.0, float(row["d_switches"]) - float(cfg.val_switch_allowance))
    over_e = max(0.0, float(row["d_energy_j"]) - float(cfg.val_energy_allowance))
    return float(row["score"]) + float(cfg.val_switch_penalty) * over_sw + float(cfg.val_energy_penalty) * over_e


def choose(rows: Sequence[Mapping[str, Any]], tie_tolerance: float) -> Mapping[str, Any]:
    """The rule of this module's docstring (by ``rule_score`` where the rows have it)."""
    if not rows:
        raise ValueError("no validated candidates to choose from")
    rows = [r for r in rows if not r["terminated"]] or list(rows)

    def key(r: Mapping[str, Any]) -> float:
        return float(r.get("rule_score", r["score"]))

    best = min(key(r) for r in rows)
    tied = [r for r in rows if key(r) <= best * (1.0 + tie_tolerance)]
    return min(tied, key=lambda r: (r["n_force_switches"], r["round"], r["hysteresis"]))


def validate_round(
    cfg: DaggerConfig,
    round_dir: Path,
    round_: int,
    ref: Mapping[str, Mapping[str, float]],
    progress: Callable[[str], None] = print,
) -> list[dict[str, Any]]:
    """Every hysteresis value of the configuration on one round's policy."""
    rows = []
    for h in cfg.val_hysteresis:
        t0 = time.perf_counter()
        params = {"policy_dir": str(round_dir), "hysteresis": float(h)}
        m = evaluate(cfg, controller_of(cfg), params, f"r{round_}h{h:g}")
        row = candidate_row(round_, float(h), m, ref)
        row["rule_score"] = rule_score(row, cfg)
        rows.append(row)
        parts = ", ".join(
            f"{s} {m[s]['e_pos_rms_deg']:.3f}° / {m[s]['n_force_switches']:.1f} sw" for s in cfg.val_scenarios
        )
        progress(
            f"  validation round {round_}, h = {h:g}: score {row['score']:.3f} × mpc-long, "
            f"rule {row['rule_score']:.3f} ({parts}; "
            f"{row['terminated']} ended early; {time.perf_counter() - t0:.0f} s)"
        )
    return rows
