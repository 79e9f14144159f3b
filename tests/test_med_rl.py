"""The MedSwing-v0 agent: the training task's reward and randomisation, the numpy actor against
torch and against an independent forward pass, and the shipped policy without torch."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from agents.med_policy import META_FILE, SHIPPED_DIR, WEIGHTS_FILE, MedActor, MedRLController, write_weights
from agents.med_task import MedTrainingEnv, check_task, reachable_range
from exo_env.med.env import MedSwingEnv
from exo_env.med.params import cgb_array

ROOT = Path(__file__).resolve().parents[1]
QUIET = {"params_probability": 0.0, "disturbance_probability": 0.0, "start_phase_probability": 0.0}


def test_action_maps_onto_the_torque_limits_and_reaches_the_env():
    env = MedTrainingEnv(task={**QUIET, "initial_state_noise": False})
    assert (env.u_lo, env.u_hi) == (0.0, 5.0)
    for a, u in ((-1.0, 0.0), (0.0, 2.5), (1.0, 5.0), (3.0, 5.0)):
        env.reset(seed=0)
        _, _, _, _, info = env.step(np.array([a], np.float32))
        assert info["torque"] == pytest.approx(u, abs=1e-6)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([math.nan]))


def test_terminal_reward_is_the_absolute_miss_and_matches_a_plain_env():
    """The wrapper's episode against MedSwingEnv driven by the same torques: same landing, and the
    return is -Σ c (u/5)² - |z_hs - z_ref| / miss_scale."""
    task = {**QUIET, "initial_state_noise": False, "miss_scale_m": 0.02, "torque_cost": 0.5}
    env = MedTrainingEnv(task=task)
    _, info0 = env.reset(seed=3)
    z_ref = info0["z_ref"]
    plain = MedSwingEnv()
    plain.reset(seed=0, options={"z_ref": z_ref})
    total, done, k, cost = 0.0, False, 0, 0.0
    while not done:
        a = 0.6 * math.sin(0.3 * k)
        cost += 0.5 * (float(np.float32(a)) + 1.0) ** 2 / 4.0  # c (u/5)², u = 2.5 (a + 1)
        _, r, done, _, info = env.step(np.array([a], np.float32))
        _, _, _, _, pinfo = plain.step(np.array([2.5 * (a + 1.0)], np.float32))
        total += r
        k += 1
    assert info["terminated_by"] == pinfo["terminated_by"] == "heel_strike"
    assert info["z_hs"] == pytest.approx(pinfo["z_hs"], abs=1e-9)
    miss = pinfo["z_hs"] - z_ref
    assert info["miss"] == pytest.approx(miss, abs=1e-9)
    assert total == pytest.approx(-cost - abs(miss) / 0.02, rel=1e-6)
    assert info["success"] == (abs(miss) <= 0.01)


def test_targets_lie_in_the_plants_reach_and_draws_are_reproducible():
    env = MedTrainingEnv(task={"params_probability": 1.0, "start_phase_probability": 0.5})
    seen = []
    for seed in range(15):
        _, info = env.reset(seed=seed)
        x = info["x"]
        reach = reachable_range(x, cgb_array(env.env.plant_cgb), 0.0, 5.0)
        if env.env is env._varied:
            assert reach is not None
            assert max(0.45, reach[0]) - 1e-12 <= info["z_ref"] <= min(1.35, reach[1]) + 1e-12
        seen.append((info["z_ref"], *x))
    again = MedTrainingEnv(task={"params_probability": 1.0, "start_phase_probability": 0.5})
    assert [(again.reset(seed=s)[1]["z_ref"], *again.env._x) for s in range(15)] == seen
    assert len({round(s[0], 6) for s in seen}) == 15


def test_reachable_range_brackets_the_nominal_thesis_values():
    """Table II from the recorded toe-off: u ≡ 0 lands at 0.4535 m, u ≡ 5 N·m at 1.3695 m
    (the prototype's closed-loop table for `zero` and `max`)."""
    env = MedSwingEnv()
    _, info = env.reset(seed=0)
    lo, hi = reachable_range(info["x"], cgb_array(env.cgb), 0.0, 5.0)
    assert lo == pytest.approx(0.4535, abs=5e-4)
    assert hi == pytest.approx(1.3695, abs=5e-4)


def test_task_errors_name_the_key():
    with pytest.raises(ValueError, match="z_ref_rang"):
        check_task({"z_ref_rang": [0.5, 1.0]})
    with pytest.raises(ValueError, match="params_probability"):
        check_task({"params_probability": 1.5})
    with pytest.raises(ValueError, match="disturbance_segments"):
        check_task({"disturbance_segments": ["arm"]})
    with pytest.raises(ValueError, match="env.randomize"):
        MedTrainingEnv({"randomize": {}})


def test_config_errors_name_file_and_key(tmp_path):
    from agents.med_rl import load_config

    good = (ROOT / "configs" / "med_sac.yaml").read_text()
    cfg = load_config(ROOT / "configs" / "med_sac.yaml")
    assert cfg.algorithm == "sac" and cfg.hyperparameters["net_arch"] == [64, 64]
    p = tmp_path / "c.yaml"
    p.write_text(good + "learning_rat: 1\n")
    with pytest.raises(ValueError, match=r"c\.yaml.*learning_rat"):
        load_config(p)
    p.write_text(good.replace("algorithm: sac", "algorithm: dqn"))
    with pytest.raises(ValueError, match="algorithm"):
        load_config(p)
    p.write_text(good.replace("cgb: kreuk2021_table2", "cgb: no_such_preset"))
    with pytest.raises(ValueError, match="env"):
        load_config(p)


def _loop_forward(layers, kind, x):
    """An independent forward pass: scalar loops in float64 with math.tanh / max(0, ·)."""
    h = [float(v) for v in x]
    for k, (w, b) in enumerate(layers):
        z = [sum(float(w[i, j]) * h[j] for j in range(len(h))) + float(b[i]) for i in range(w.shape[0])]
        if k < len(layers) - 1:
            h = [max(0.0, v) if kind == "sac" else math.tanh(v) for v in z]
        else:
            h = z
    a = h[0]
    return math.tanh(a) if kind == "sac" else min(1.0, max(-1.0, a))


@pytest.mark.parametrize("kind", ["sac", "ppo"])
def test_numpy_actor_equals_an_independent_forward_pass(tmp_path, kind):
    rng = np.random.default_rng(1)
    layers = [
        (rng.normal(size=(7, 10)).astype(np.float32), rng.normal(size=7).astype(np.float32)),
        (rng.normal(size=(5, 7)).astype(np.float32), rng.normal(size=5).astype(np.float32)),
        (rng.normal(size=(1, 5)).astype(np.float32), rng.normal(size=1).astype(np.float32)),
    ]
    actor = MedActor.load(write_weights(tmp_path / WEIGHTS_FILE, layers, kind))
    x = rng.normal(size=(200, 10)).astype(np.float32) * 0.5
    got = actor.action(x)[:, 0]
    want = np.array([_loop_forward(layers, kind, xi) for xi in x])
    np.testing.assert_allclose(got, want, atol=5e-5)
    assert np.any(np.abs(want) == 1.0) or kind == "sac"  # PPO's clip is exercised


def test_weights_file_with_objects_is_refused(tmp_path):
    p = tmp_path / WEIGHTS_FILE
    with open(p, "wb") as f:
        np.savez(f, format_version=np.array(1), kind=np.array("sac"), action_weight=np.array([{"x": 1}], dtype=object))
    with pytest.raises(ValueError, match="not a policy weights file"):
        MedActor.load(p)


def _shipped_observations(n_uniform: int = 3000) -> np.ndarray:
    env = MedSwingEnv(randomize={"initial_state": True})
    ctl = MedRLController()
    out = []
    for k, z in enumerate(np.linspace(0.5, 1.3, 9)):
        obs, _ = env.reset(seed=k, options={"z_ref": float(z)})
        ctl.reset(k, env.describe())
        done = False
        while not done:
            out.append(obs)
            obs, _, done, _, _ = env.step(ctl.act(obs))
    rng = np.random.default_rng(0)
    lo, hi = env.observation_space.low, env.observation_space.high
    lo, hi = np.maximum(lo, -3.0), np.minimum(hi, 3.0)  # the box's rate bounds (±200 rad/s) saturate every unit
    return np.concatenate([np.array(out, np.float32), rng.uniform(lo, hi, (n_uniform, len(lo))).astype(np.float32)])


def test_shipped_numpy_actor_equals_the_torch_actor():
    """The shipped weights against SB3's own deterministic action of ``policy.zip``'s tensors
    (read with torch's weights-only loader into a freshly built SB3 model of the shipped config)."""
    pytest.importorskip("stable_baselines3")
    torch = pytest.importorskip("torch")
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.med_rl import _make_model, load_config, torch_actor_action
    from agents.mlp_policy import zip_state_dict

    cfg = load_config(SHIPPED_DIR / "config.yaml")
    model = _make_model(cfg, DummyVecEnv([lambda: MedTrainingEnv(cfg.env, cfg.task)]))
    model.policy.load_state_dict({k: torch.as_tensor(v) for k, v in zip_state_dict(SHIPPED_DIR / "policy.zip").items()})
    x = _shipped_observations()
    want = torch_actor_action(model, x)
    ctl = MedRLController()
    got = np.array([ctl.actor.action(xi) for xi in x])  # one observation at a time, as in closed loop
    # float32 sums in another order than torch: within 1e-5 of a (2.5e-5 N·m)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)
    np.testing.assert_allclose(ctl.actor.action(x), want, rtol=0, atol=1e-5)
    assert np.ptp(want) > 0.5  # the observations exercise a wide range of torques


def test_shipped_policy_registered_and_acts_without_torch():
    """In a process where importing torch or stable_baselines3 fails, the registered ``rl``
    controller loads the shipped policy and lands the nominal swing."""
    code = textwrap.dedent(
        """
        import sys, importlib.abc
        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("torch", "stable_baselines3"):
                    raise ImportError(f"{name} blocked")
        sys.meta_path.insert(0, Block())
        from exo_harness.harness import make_controller
        from exo_env.med.env import MedSwingEnv
        env = MedSwingEnv()
        ctl = make_controller("rl", env="med-swing")
        obs, _ = env.reset(seed=0)
        ctl.reset(0, env.describe())
        done = False
        while not done:
            obs, _, done, _, info = env.step(ctl.act(obs))
        assert "torch" not in sys.modules and "stable_baselines3" not in sys.modules
        print(info["terminated_by"], info["z_hs"], info["momentum_used"])
        """
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    reason, z_hs, impulse = r.stdout.split()
    assert reason == "heel_strike"
    assert 0.45 < float(z_hs) < 1.4 and float(impulse) > 0.0


def test_controller_refuses_a_policy_for_other_observations(tmp_path):
    for name in ("policy.json", WEIGHTS_FILE):
        (tmp_path / name).write_bytes((SHIPPED_DIR / name).read_bytes())
    meta = json.loads((tmp_path / "policy.json").read_text())
    meta["observation_names"] = ["hip_angle", *meta["observation_names"][1:]]
    (tmp_path / "policy.json").write_text(json.dumps(meta))
    ctl = MedRLController(tmp_path)
    env = MedSwingEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="missing: hip_angle"):
        ctl.reset(0, env.describe())


def test_controller_picks_its_observations_by_name_under_the_cmg():
    """The CMG actuator appends the gimbal angle and the momentum left to the observation: the
    agent reads its own entries by name, so it decides as with the torque actuator."""
    torque_env, cmg_env = MedSwingEnv(), MedSwingEnv(actuator="cmg")
    obs_t, _ = torque_env.reset(seed=0)
    obs_c, _ = cmg_env.reset(seed=0)
    a, b = MedRLController(), MedRLController()
    a.reset(0, torque_env.describe())
    b.reset(0, cmg_env.describe())
    x = np.asarray(obs_t[:4], dtype=np.float64)
    assert b.torque(x, obs_c) == a.torque(x, obs_t)
    assert len(obs_c) > len(obs_t)


def test_config_with_a_duplicate_key_is_refused(tmp_path):
    from agents.med_rl import load_config

    p = tmp_path / "dup.yaml"
    p.write_text("algorithm: sac\nseed: 0\nseed: 1\ntotal_timesteps: 10\n")
    with pytest.raises(ValueError, match="duplicate key 'seed'"):
        load_config(p)


def test_a_training_run_of_a_few_hundred_steps_writes_its_policy_and_curve_and_no_sb3_temp_dir(tmp_path, monkeypatch):
    """The mechanics of ``agents.med_rl.train`` (not its learning): a 300-step SAC run writes the
    numpy actor (equal to the torch actor, checked inside ``train``), its curve (CSV with a row
    per evaluation, PNG), its configuration and command, and makes no ``SB3-<date>`` directory
    in the temporary directory (SB3's default logger would, at every run)."""
    pytest.importorskip("torch")
    import tempfile

    from agents.med_rl import read_progress, train

    temp = tmp_path / "tmp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    text = (ROOT / "configs" / "med_sac.yaml").read_text()
    for old, new in (
        ("total_timesteps: 60000", "total_timesteps: 300"),
        ("every: 5000", "every: 150"),
        ("episodes: 40", "episodes: 2"),
        ("learning_starts: 2000", "learning_starts: 100"),
        ("batch_size: 256", "batch_size: 32"),
    ):
        assert old in text
        text = text.replace(old, new)
    config = tmp_path / "tiny.yaml"
    config.write_text(text)
    out = train(config, tmp_path / "run", quiet=True)
    for name in (
        "policy.zip",
        WEIGHTS_FILE,
        META_FILE,
        "config.yaml",
        "command.txt",
        "progress.csv",
        "training_curve.png",
    ):
        assert (out / name).is_file(), name
    curve = read_progress(out / "progress.csv")
    assert list(curve["timesteps"]) == [150, 300]
    assert np.all(np.isfinite(curve["eval_abs_miss_m"]))
    assert json.loads((out / META_FILE).read_text())["total_timesteps"] == 300
    assert [p.name for p in temp.iterdir() if p.name.startswith("SB3")] == []
