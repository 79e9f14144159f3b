"""Extending the project without editing it: a throw-away package, installed into a site
directory with its distribution metadata (as pip would), declares a controller and a toy
environment through the entry points; ``exo compare`` runs them in a fresh interpreter."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

TOY_PACKAGE = '''
"""A toy environment and a controller for it: x' = x + u dt, reward -x^2."""
import gymnasium as gym
import numpy as np

from exo_harness.envs import EnvProfile, TableRow
from exo_harness.scenario import Scenario


class ToyEnv(gym.Env):
    observation_space = gym.spaces.Box(-10.0, 10.0, (1,), np.float64)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.k = float(self.np_random.uniform(0.5, 1.0)), 0
        return np.array([self.x]), {"t": 0.0, "x": self.x}

    def step(self, action):
        self.x += 0.1 * float(np.clip(action[0], -1, 1))
        self.k += 1
        return np.array([self.x]), -self.x**2, False, self.k >= 20, {"t": 0.1 * self.k, "x": self.x}

    def describe(self):
        return {"dt": 0.1}


class ToyProfile(EnvProfile):
    key = "toy"
    title = "a toy integrator"
    default_gait = "none"
    scenarios = {"nominal": Scenario("nominal", "x(0) in [0.5, 1], 20 steps", env="toy")}
    default_scenarios = ("nominal",)
    metric_units = {"x_rms": "-", "x_end": "-"}
    table_rows = (TableRow("x_rms", "x_rms", "-"), TableRow("x_end", "x(end)", "-"))
    bar_metrics = ("x_rms", "x_end")

    def env_kwargs(self, spec, preview_steps=0):
        return {}

    def make_env(self, kwargs):
        return ToyEnv()

    def check_action(self, action, env, where):
        return np.asarray(action, dtype=np.float64).reshape(1)

    def run_metrics(self, trace, env, spec):
        x = trace["x"]
        return {"x_rms": float(np.sqrt(np.mean(x**2))), "x_end": float(x[-1])}

    def gait_name(self, env):
        return "none"


class Damp:
    """u = -gain x"""

    def __init__(self, gain=1.0):
        self.gain = gain

    def reset(self, seed, description):
        pass

    def act(self, obs):
        return np.array([-self.gain * obs[0]])


class HalfTorque:
    """MedSwing-v0: half the torque limit, always."""

    def reset(self, seed, description):
        self.u = 0.5 * float(description.torque_limits[1])

    def act(self, obs):
        return np.array([self.u], dtype=np.float32)


def controller_entries():
    return [
        {"name": "damp", "entry_point": "toyplug:Damp", "envs": ["toy"]},
        {"name": "half-torque", "entry_point": "toyplug:HalfTorque", "envs": ["med-swing"]},
    ]
'''


def _install(site: Path) -> None:
    """``toyplug`` into ``site`` with its ``dist-info`` (METADATA, entry_points.txt): what
    ``pip install`` leaves, without a network or a build."""
    (site / "toyplug").mkdir(parents=True)
    (site / "toyplug" / "__init__.py").write_text(TOY_PACKAGE)
    info = site / "toyplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toyplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        textwrap.dedent(
            """\
            [exo_harness.controllers]
            toyplug = toyplug:controller_entries

            [exo_harness.environments]
            toy = toyplug:ToyProfile
            """
        )
    )
    (info / "RECORD").write_text("")


def _exo(site: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = os.pathsep.join([str(site), str(REPO)])
    return subprocess.run(
        [sys.executable, "-m", "exo_harness.cli", *args], capture_output=True, text=True, timeout=300, env=env, cwd=cwd
    )


def test_an_installed_package_adds_a_controller_and_an_environment_to_exo_compare(tmp_path):
    site = tmp_path / "site"
    _install(site)
    # a controller of the package on one of the project's environments, by its registered name
    med = _exo(site, tmp_path, "compare", "--env", "med-swing", "--controllers", "half-torque", "zero",
               "--scenarios", "nominal", "--seeds", "1", "--no-figures", "--out", str(tmp_path / "med"))  # fmt: skip
    assert med.returncode == 0, med.stderr
    runs = json.loads((tmp_path / "med" / "summary.json").read_text())
    assert {r["controller"] for r in runs} == {"half-torque", "zero"}
    half = next(r for r in runs if r["controller"] == "half-torque")
    assert half["metrics"]["momentum_nms"] > 0  # it applied its torque (∫u dt)
    # the package's own environment: the harness's tables, with no change to the harness
    toy = _exo(site, tmp_path, "compare", "--env", "toy", "--seeds", "3", "--out", str(tmp_path / "toy"))
    assert toy.returncode == 0, toy.stderr
    runs = json.loads((tmp_path / "toy" / "summary.json").read_text())
    assert [r["controller"] for r in runs] == ["damp"] * 3 and {r["seed"] for r in runs} == {0, 1, 2}
    for r in runs:  # x_k+1 = x_k - 0.1 x_k from x0 in [0.5, 1]: x(end) = x0 0.9^20
        assert 0.5 * 0.9**20 <= r["metrics"]["x_end"] <= 0.9**20 + 1e-12
    md = (tmp_path / "toy" / "summary.md").read_text()
    assert "a toy integrator" in md and "| x(end) | - |" in md and "`damp`" in md
    csv_head = (tmp_path / "toy" / "summary.csv").read_text().splitlines()[0]
    assert csv_head.startswith("table,side,scenario,metric,parameter,unit,damp__mean")
    assert (tmp_path / "toy" / "figures" / "compare__metrics.png").is_file()
