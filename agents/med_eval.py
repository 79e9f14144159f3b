"""Evaluate MedSwing-v0 controllers (a trained agent beside the baselines and MPCs) on the
nominal, reference-sweep and mismatch-random scenarios: success rate and torque use.

    python -m agents.med_eval --controllers rl,parabolic,mld-l0,zero --seeds 20

Scenarios (CGB plant, torque actuator 0-5 N·m, controller model = Table II):

* ``nominal``: Table II plant, the recorded toe-off, z_ref = 0.7 m (deterministic: one episode);
* ``reference-sweep``: as nominal, z_ref ∈ {0.5, 0.6, …, 1.3} m (9 episodes);
* ``reference-sweep-perturbed``: the sweep with ``seeds`` start states each, perturbed by the
  environment's initial-state noise (σ_θ = 0.01 rad, σ_θ̇ = 0.05 rad/s);
* ``mismatch-random``: ``seeds`` plants with CGB parameters uniform in the Table I bounds (total
  mass fixed), from toe-off, z_ref at 55.3 % of each plant's constant-torque reach (the fraction
  the thesis's mismatch case sits at); a plant that falls under u ≡ 0 or u ≡ 5 N·m has no reach
  and is skipped (the count is reported).

Success: |z_hs − z_ref| ≤ 1 cm; a fall counts as a miss of z_ref. Torque use: ∫u dt (the MED's
momentum, N·m·s) and the peak torque per episode, averaged over the scenario's episodes.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from agents.med_task import landing_miss, reachable_range
from exo_env.med.env import MedSwingEnv
from exo_env.med.params import cgb_array

SUCCESS_M = 0.01
SWEEP = tuple(round(0.5 + 0.1 * k, 1) for k in range(9))
MISMATCH_FRACTION = 0.553
SCENARIOS = ("nominal", "reference-sweep", "reference-sweep-perturbed", "mismatch-random")
SEED0 = 10_000  # evaluation seeds start here (training draws from its own seeded stream)


Episode = tuple[MedSwingEnv, int, dict[str, Any]]


def episodes(scenario: str, n_seeds: int) -> tuple[list[Episode], int]:
    """(env, seed, reset options) of each episode of a scenario, and the number of plants skipped."""
    if scenario == "nominal":
        return [(MedSwingEnv(), SEED0, {"z_ref": 0.7})], 0
    if scenario == "reference-sweep":
        env = MedSwingEnv()
        return [(env, SEED0, {"z_ref": z}) for z in SWEEP], 0
    if scenario == "reference-sweep-perturbed":
        env = MedSwingEnv(randomize={"initial_state": True})
        return [(env, SEED0 + k, {"z_ref": z}) for z in SWEEP for k in range(n_seeds)], 0
    if scenario == "mismatch-random":
        env = MedSwingEnv(randomize={"params": True})
        u_lo, u_hi = env.torque_limits
        out: list[Episode] = []
        seed = SEED0
        while len(out) < n_seeds and seed < SEED0 + 50 * n_seeds:
            _, info = env.reset(seed=seed)  # the same seed draws the same plant again at the episode's reset
            reach = reachable_range(info["x"], cgb_array(env.plant_cgb), u_lo, u_hi)
            if reach is not None:
                out.append((env, seed, {"z_ref": reach[0] + MISMATCH_FRACTION * (reach[1] - reach[0])}))
            seed += 1
        return out, seed - SEED0 - len(out)
    raise ValueError(f"scenario must be one of {SCENARIOS}, got {scenario!r}")


def run_episode(env: MedSwingEnv, controller: Any, seed: int, options: dict[str, Any]) -> dict[str, float]:
    obs, info = env.reset(seed=seed, options=options)
    controller.reset(seed, env.describe())
    peak, done, t_decide = 0.0, False, 0.0
    while not done:
        t0 = time.perf_counter()
        a = controller.act(obs)
        t_decide = max(t_decide, time.perf_counter() - t0)
        obs, _, done, _, info = env.step(a)
        peak = max(peak, float(info["torque"]))
    miss = landing_miss(info)
    return {
        "z_ref": float(info["z_ref"]),
        "miss": miss,
        "success": abs(miss) <= SUCCESS_M,
        "fell": info["terminated_by"] not in ("heel_strike", "no_heel_strike"),
        "impulse": float(info["momentum_used"]),
        "peak": peak,
        "max_decision_s": t_decide,
    }


def evaluate(factory: Callable[[], Any], scenario: str, n_seeds: int) -> dict[str, Any]:
    eps, skipped = episodes(scenario, n_seeds)
    rows = [run_episode(env, factory(), seed, opts) for env, seed, opts in eps]
    miss = np.array([abs(r["miss"]) for r in rows])
    return {
        "episodes": len(rows),
        "skipped": skipped,
        "success": float(np.mean([r["success"] for r in rows])),
        "abs_miss_mean_m": float(miss.mean()),
        "abs_miss_median_m": float(np.median(miss)),
        "falls": int(sum(r["fell"] for r in rows)),
        "impulse_mean_nms": float(np.mean([r["impulse"] for r in rows])),
        "peak_mean_nm": float(np.mean([r["peak"] for r in rows])),
    }


def controller_factory(name: str) -> Callable[[], Any]:
    """A baseline (``MED_CONTROLLERS``), ``rl`` (the shipped agent) or ``NAME=DIR``: a policy directory."""
    if name == "rl":
        from agents.med_policy import MedRLController

        return MedRLController
    if "=" in name:
        from agents.med_policy import MedRLController

        d = name.split("=", 1)[1]
        return lambda: MedRLController(d)
    from baselines.med import MED_CONTROLLERS

    if name not in MED_CONTROLLERS:
        raise ValueError(f"controller {name!r} unknown; known: {', '.join(MED_CONTROLLERS)} or NAME=POLICY_DIR")
    return MED_CONTROLLERS[name]


def table(results: dict[str, dict[str, dict[str, Any]]]) -> str:
    lines = [
        "| scenario | controller | episodes | success (≤ 1 cm) | mean / median abs(z_hs − z_ref) (cm) "
        "| falls | ∫u dt (N·m·s) | peak u (N·m) |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for scenario, per in results.items():
        for ctrl, r in per.items():
            ep = f"{r['episodes']}" + (f" ({r['skipped']} plants skipped)" if r["skipped"] else "")
            lines.append(
                f"| {scenario} | {ctrl} | {ep} | {100 * r['success']:.0f} % | "
                f"{100 * r['abs_miss_mean_m']:.2f} / {100 * r['abs_miss_median_m']:.2f} | {r['falls']} | "
                f"{r['impulse_mean_nms']:.3f} | {r['peak_mean_nm']:.2f} |"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.med_eval", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--controllers",
        default="rl,parabolic,mld-l0,zero",
        help="comma-separated MED_CONTROLLERS names or NAME=POLICY_DIR (default: rl,parabolic,mld-l0,zero)",
    )
    p.add_argument("--scenarios", default=",".join(SCENARIOS), help=f"comma-separated, of {', '.join(SCENARIOS)}")
    p.add_argument("--seeds", type=int, default=20, help="seeds per target / plants (perturbed sweep, mismatch-random)")
    p.add_argument("--json", help="also write the results as JSON here")
    args = p.parse_args(argv)
    if args.seeds < 1:
        p.error("--seeds must be >= 1")
    names = [c for c in args.controllers.split(",") if c]
    factories = {n.split("=", 1)[0]: controller_factory(n) for n in names}
    results: dict[str, dict[str, dict[str, Any]]] = {}
    for scenario in [s for s in args.scenarios.split(",") if s]:
        if scenario not in SCENARIOS:
            p.error(f"scenario {scenario!r} unknown; known: {', '.join(SCENARIOS)}")
        results[scenario] = {}
        for label, factory in factories.items():
            t0 = time.perf_counter()
            results[scenario][label] = r = evaluate(factory, scenario, args.seeds)
            print(
                f"{scenario:26s} {label:10s} success {100 * r['success']:5.1f} %  "
                f"|miss| {100 * r['abs_miss_mean_m']:.2f} cm  ({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )
    print()
    print(table(results))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    return 0 if all(math.isfinite(r["abs_miss_mean_m"]) for per in results.values() for r in per.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
