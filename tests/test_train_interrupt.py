"""Ctrl-C (SIGINT) and SIGTERM stop a training run promptly, after a whole step, keeping its
checkpoint and log (agents/stop_signals.py, agents/ppo.py)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from agents.stop_signals import StopRequest, stop_requests

ROOT = Path(__file__).resolve().parents[1]

# a run far too long to finish, small enough to start at once; a checkpoint every 64 steps
# shows that learn() is running
TINY = """\
seed: 0
n_envs: 2
n_threads: 1
torch_threads: 1
action_space: force-levels
total_timesteps: 100000000
checkpoint_every: 64
env: {gait: opensim_subject01, noise: small, n_cycles: 1}
ppo: {n_steps: 32, batch_size: 64, n_epochs: 1, net_arch: [8]}
"""


def test_the_first_signal_is_a_request_the_second_stops_at_once():
    # whatever the handlers were before (a process started with SIGINT ignored, as background
    # jobs and some CI runners are, has SIG_IGN rather than Python's default), they come back
    previous = signal.getsignal(signal.SIGTERM)
    previous_int = signal.getsignal(signal.SIGINT)
    with stop_requests() as stop:
        assert stop == StopRequest() and not stop.requested
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)  # the handler runs at the next bytecode
        assert stop.requested and stop.name == "SIGTERM"
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
    assert signal.getsignal(signal.SIGTERM) is previous and signal.getsignal(signal.SIGINT) is previous_int


def test_ctrl_c_stops_exo_train_ppo_promptly_and_keeps_the_checkpoint(tmp_path):
    from agents.ppo_checkpoints import latest_checkpoint

    cfg, out = tmp_path / "tiny.yaml", tmp_path / "run"
    cfg.write_text(TINY)
    argv = [sys.executable, "-m", "exo_harness.cli", "train", "ppo", "--config", str(cfg), "--out", str(out), "--quiet"]
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240  # start-up: torch, the environments (numba's cache)
        while not list((out / "checkpoints").glob("*.json")):
            assert proc.poll() is None, proc.communicate()[1]
            assert time.monotonic() < deadline, "training did not start"
            time.sleep(0.1)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        stopped_in = time.monotonic() - sent
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert stopped_in < 10.0, f"{stopped_in:.1f} s after SIGINT"
    m = re.search(r"SIGINT: stopped after (\d+) of 100000000 steps; checkpoint (\S+) written", err)
    assert m, err
    zip_path, _, steps = latest_checkpoint(out)
    assert steps == int(m[1]) > 0 and str(zip_path) == m[2]
    assert f"--out {out} --resume" in err and (out / "progress.csv").is_file()
