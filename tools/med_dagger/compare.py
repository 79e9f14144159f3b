"""``med-dagger`` runs side by side on the validation walkers with seeds their choices did not
use: the choice between training variants (the round of each was chosen inside its run).

    python -m tools.med_dagger.compare --config configs/med_dagger.yaml --seeds 102 103 104 \\
        --policy base=DIR --policy wide=DIR

Each policy (and the expert once) over the validation walkers' toe-offs × ``--seeds`` × the
config's validation targets, on the targets reachable from each start (the rule of
:mod:`tools.med_dagger.train`); prints one line per policy: success rate, falls, runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from agents.med_policy import MedActor
from tools.med_dagger.train import OBS_NAMES, Learner, load_config, validate


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--seeds", type=int, nargs="+", required=True, help="validation seeds (below 1000)")
    ap.add_argument("--policy", action="append", required=True, metavar="NAME=DIR")
    args = ap.parse_args(argv)
    if any(s >= 1000 for s in args.seeds):
        raise SystemExit("--seeds: 1000 and above are the evaluation seeds, not for a choice")
    cfg = load_config(args.config)
    cfg["validation"]["seeds"] = list(args.seeds)
    from exo_env.med.env import BASE_NAMES

    index = np.array([BASE_NAMES.index(n) for n in OBS_NAMES])
    cache: dict = {}
    print(f"expert {cfg['expert']}: {validate(cfg, None, cfg['expert'], cache)}", flush=True)
    for item in args.policy:
        name, _, d = item.partition("=")
        learner = Learner(MedActor.load(Path(d) / "policy_weights.npz"), index)
        print(f"{name}: {validate(cfg, learner, cfg['expert'], cache)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
