"""The callbacks of a PPO run (checkpoints, the stop signals, the log's progress) and SB3's logger
formats."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from agents.ppo_checkpoints import save_checkpoint
from agents.ppo_config import PPOConfig
from agents.stop_signals import StopRequest, stop_callback

# the last training run's time split (``_callbacks``' TimeSplit): rollouts against updates
TIME_SPLIT: dict[str, float] = {}


def _callbacks(
    cfg: PPOConfig,
    venv: Any,
    out_dir: Path,
    total: int,
    plain_progress: bool,
    wall: Callable[[], float],
    cpu: Callable[[], float] | None = None,
    stop: StopRequest | None = None,
) -> list[Any]:
    """Periodic checkpoints (and, with ``plain_progress``, the simple progress printer: when
    progress is shown without rich's bar); ``wall()``: the run's training
    time [s], ``cpu()``: its process CPU time [s]; ``stop``: ends the run after the step in
    which it was requested."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Checkpoints(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.last = None

        def _on_training_start(self) -> None:
            self.last = self.num_timesteps

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last >= cfg.checkpoint_every:
                save_checkpoint(self.model, venv, out_dir / "checkpoints", wall(), None if cpu is None else cpu())
                self.last = self.num_timesteps
            return True

    class TimeSplit(BaseCallback):
        """Where the training time goes: collecting rollouts (stepping the environments, the
        policy's forward passes, normalisation) against the PPO updates in between, as wall and
        process CPU time [s] (``TIME_SPLIT``, written into policy.json)."""

        def _on_training_start(self) -> None:
            TIME_SPLIT.clear()
            TIME_SPLIT.update(dict.fromkeys(("rollout_wall_s", "rollout_cpu_s", "update_wall_s", "update_cpu_s"), 0.0))
            self.mark = None  # (wall, cpu) at the end of the last rollout

        def _on_rollout_start(self) -> None:
            now = (time.perf_counter(), time.process_time())
            if self.mark is not None:
                TIME_SPLIT["update_wall_s"] += now[0] - self.mark[0]
                TIME_SPLIT["update_cpu_s"] += now[1] - self.mark[1]
            self.start = now

        def _on_rollout_end(self) -> None:
            self.mark = (time.perf_counter(), time.process_time())
            TIME_SPLIT["rollout_wall_s"] += self.mark[0] - self.start[0]
            TIME_SPLIT["rollout_cpu_s"] += self.mark[1] - self.start[1]

        def _on_step(self) -> bool:
            return True

        def _on_training_end(self) -> None:  # the last update follows the last rollout
            if self.mark is not None:
                TIME_SPLIT["update_wall_s"] += time.perf_counter() - self.mark[0]
                TIME_SPLIT["update_cpu_s"] += time.process_time() - self.mark[1]

    class Progress(BaseCallback):
        """One line every ~5 % of the run (when tqdm + rich are not both available)."""

        def _on_training_start(self) -> None:
            self.t0, self.next = time.perf_counter(), 0.05

        def _on_step(self) -> bool:
            frac = self.num_timesteps / total
            if frac >= self.next or self.num_timesteps >= total:
                elapsed = time.perf_counter() - self.t0
                print(
                    f"  {100 * min(frac, 1):5.1f} %  {self.num_timesteps}/{total} steps  ({elapsed:.0f} s)", flush=True
                )
                while self.next <= frac:
                    self.next += 0.05
            return True

    out = [Checkpoints(), TimeSplit()] + ([stop_callback(stop)] if stop is not None else [])
    if plain_progress:
        out.append(Progress())
    return out


def _rich_progress_available() -> bool:
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def _logger_formats(progress: bool = True) -> list[str]:
    """SB3's log outputs: the CSV log always, its stdout table only with progress output."""
    formats = ["csv", "stdout"] if progress else ["csv"]
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        return formats
    return formats + ["tensorboard"]
