"""How well can a controller know its tracking error under noise? The measurement, a linear map of
``dagger``'s features, ``dagger``'s learned estimator and ``mpc-long``'s Kalman filter against the
simulator's true error.

    python -m tools.studies.tracking_estimation [--policy DIR] [--scenario large-noise] [--seeds 16] [--out DIR]

A ``dagger`` policy (``--policy``; default the shipped one) controls each episode of the validation
walkers (seeds 200 …; below the evaluation seeds, used for no choice); ``mpc-long`` runs beside it
as a shadow (it decides, its decision is not applied, it is told the applied level), so that its
estimate (``last_estimate``) is that of the same closed loop. Per step the true tracking error
(e = φ2 − φ2*, ė) comes from the environment's ``info``. Reported RMS errors [°, °/s]:

* ``measured``: the measured angle and rate errors themselves;
* ``features, linear``: a ridge regression (λ = 10 on standardised features) of the true error
  on the policy's features without its estimator's outputs, fitted on the even episodes and
  scored on the odd ones: what the features hold linearly;
* ``learned estimator`` (a policy with one): its (ê, ê̇), on the odd episodes;
* ``mpc-long (Kalman)``: the expert's estimate, on the odd episodes.

``tracking_estimation.json`` and ``.csv`` go to ``--out`` (default ``results/tracking_estimation``).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from agents.dagger import DEFAULT_POLICY_DIR, DaggerController, FeatureBuilder
from agents.tracking_estimator import OUTPUTS
from exo_env.env import KneeExoEnv
from exo_env.gait.library import gaits_in_split
from exo_harness.harness import make_controller
from exo_harness.knee_exo import SCENARIOS

SEED0 = 200


def run(policy_dir: Path, scenario: str, n_seeds: int, progress: Any = print) -> dict[str, Any]:
    c = DaggerController(policy_dir)
    env_options = {"preview_steps": c.required_preview_steps, **c.required_env_options}
    rows: dict[str, list[Any]] = {k: [] for k in ("f", "true", "meas", "kf", "est", "episode")}
    episode = 0
    for walker in gaits_in_split("validation"):
        env = KneeExoEnv(gait=walker, **SCENARIOS[scenario].env_kwargs(), **env_options)
        d = env.describe()
        names = list(d.observation_names)
        b = c.builder
        forces = b.level_forces_n if b.actuator_signal else None
        plain = FeatureBuilder(names, d.force_levels.commands, d.n_rails, b.lags, b.filters, forces)  # no estimator
        ia, iar, ir, irr = (names.index(n) for n in ("shank_angle", "shank_angle_ref", "shank_rate", "shank_rate_ref"))
        expert = make_controller("mpc-long")
        for k in range(n_seeds):
            seed = SEED0 + k
            obs, info = env.reset(seed=seed)
            c.reset(seed, d)
            expert.reset(seed, d)
            plain.reset(d.noise)
            while True:
                truth = (info["shank_angle"] - info["shank_angle_ref"], info["shank_rate"] - info["shank_rate_ref"])
                rows["f"].append(plain.features(obs))
                expert.act(obs.copy())
                rows["kf"].append(expert.last_estimate)
                level = c.decide(obs)
                est = c.builder.last_estimate
                rows["est"].append(est if est is not None else np.full(len(OUTPUTS), np.nan))
                expert.set_applied_level(level)
                rows["true"].append(truth)
                rows["meas"].append((obs[ia] - obs[iar], obs[ir] - obs[irr]))
                rows["episode"].append(episode)
                obs, _, term, trunc, info = env.step(d.force_levels.commands[level])
                if term or trunc:
                    break
            episode += 1
        progress(f"  {walker}: {n_seeds} episodes")
    R = {k: np.asarray(v, dtype=np.float64) for k, v in rows.items()}
    odd = R["episode"] % 2 == 1
    f = R["f"]
    mu, sd = f.mean(axis=0), f.std(axis=0)
    sd[sd < 1e-12] = 1.0
    X = np.c_[(f - mu) / sd, np.ones(len(f))]
    A = X[~odd]
    W = np.linalg.solve(A.T @ A + 10.0 * np.eye(A.shape[1]), A.T @ R["true"][~odd])
    linear = X @ W

    def rms(est: np.ndarray) -> list[float]:
        err = est[odd] - R["true"][odd]
        return [round(math.degrees(float(np.sqrt(np.mean(err[:, i] ** 2)))), 4) for i in range(2)]

    table = {
        "measured": rms(R["meas"]),
        "features, linear": rms(linear),
        "learned estimator": rms(R["est"]) if np.all(np.isfinite(R["est"])) else None,
        "mpc-long (Kalman)": rms(R["kf"]),
        "true error (RMS)": rms(np.zeros_like(R["true"])),
    }
    return {
        "policy": str(policy_dir),
        "scenario": scenario,
        "walkers": gaits_in_split("validation"),
        "seeds": list(range(SEED0, SEED0 + n_seeds)),
        "samples": int(len(f)),
        "episodes": episode,
        "rms_deg_and_deg_s": table,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tools.studies.tracking_estimation", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--policy", default=str(DEFAULT_POLICY_DIR), help="a dagger policy directory (default: the shipped)")
    p.add_argument("--scenario", default="large-noise", choices=sorted(SCENARIOS))
    p.add_argument("--seeds", type=int, default=16, help="episodes per validation walker (seeds 200 …)")
    p.add_argument("--out", default="results/tracking_estimation")
    args = p.parse_args(argv)
    print(f"tracking estimation: {args.policy} on the validation walkers, {args.scenario}, {args.seeds} seeds each")
    res = run(Path(args.policy), args.scenario, args.seeds)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "tracking_estimation.json").write_text(json.dumps(res, indent=1) + "\n")
    with open(out / "tracking_estimation.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["estimate", "rms_e_deg", "rms_de_deg_s"])
        for name, v in res["rms_deg_and_deg_s"].items():
            if v is not None:
                w.writerow([name, *v])
    for name, v in res["rms_deg_and_deg_s"].items():
        if v is not None:
            print(f"  {name:<20} e {v[0]:.3f}°   ė {v[1]:.2f}°/s")
    print(f"wrote {out / 'tracking_estimation.json'} and .csv ({res['samples']} steps, {res['episodes']} episodes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
