"""Training curves of PPO runs: the episode reward mean against the timesteps, from SB3's CSV
logs (``training_curve.png`` of a run, one figure over several runs)."""

from __future__ import annotations

from pathlib import Path


def _reward_curve(run_dir: Path) -> tuple[list[int], list[float]]:
    """(timesteps, episode reward mean) from a run's CSV logs (all resumed parts)."""
    import csv

    points: dict[int, float] = {}
    for f in sorted(run_dir.glob("progress*.csv")):
        with open(f, newline="") as fh:
            for row in csv.DictReader(fh):
                t, r = row.get("time/total_timesteps", ""), row.get("rollout/ep_rew_mean", "")
                if t and r:
                    points[int(float(t))] = float(r)
    if not points:
        raise ValueError(f"{run_dir}: no logged episode rewards (rollout/ep_rew_mean) yet")
    ts = sorted(points)
    return ts, [points[t] for t in ts]


def plot_training_curves(runs: dict[str, str | Path], path: str | Path, title: str = "PPO on KneeExo-v0") -> Path:
    """One PNG with the episode reward mean vs timesteps of each run (label -> run directory)."""
    from exo_env.figure_io import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(6, 3.5))
    for label, run_dir in runs.items():
        ts, rewards = _reward_curve(Path(run_dir))
        ax.plot(ts, rewards, marker="." if len(ts) < 50 else None, label=label)
    ax.set_xlabel("timesteps")
    ax.set_ylabel("episode reward (mean, symlog)")
    # early episodes end at the angle bound and are charged its cost for every remaining step:
    # a linear axis would hide the later progress
    ax.set_yscale("symlog", linthresh=100.0)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if len(runs) > 1:
        ax.legend()
    fig.tight_layout()
    return save_figure(fig, path, dpi=120)


def training_curve(out_dir: str | Path) -> Path:
    """``training_curve.png``: episode reward mean vs timesteps from the run's CSV logs."""
    out = Path(out_dir)
    return plot_training_curves({"": out}, out / "training_curve.png")
