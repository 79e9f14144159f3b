"""med-dagger (agents/med_policy.py, tools/med_dagger/train.py): the imitation of the
landing-aware NMPC on MedSwing-v0: the standardisation folded into the shipped numpy actor, a
training run of a few episodes, and the shipped policy."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml


def _torch():
    return pytest.importorskip("torch", reason="training needs torch (the 'rl' or 'test' extra)")


def test_folding_the_standardisation_into_the_first_layer_is_exact():
    from agents.med_policy import MedActor
    from tools.med_dagger.train import layers_folded

    torch = _torch()
    torch.manual_seed(3)
    net = torch.nn.Sequential(
        torch.nn.Linear(9, 16), torch.nn.Tanh(), torch.nn.Linear(16, 16), torch.nn.Tanh(), torch.nn.Linear(16, 1)
    )
    rng = np.random.default_rng(0)
    mean, std = rng.normal(size=9), rng.uniform(0.2, 3.0, 9)
    X = rng.normal(size=(50, 9)) * std + mean
    with torch.no_grad():
        ref = torch.clamp(net(torch.as_tensor((X - mean) / std, dtype=torch.float32)), -1, 1).numpy()[:, 0]
    actor = MedActor(layers_folded(net, mean, std), "ppo")
    got = actor.action(X.astype(np.float32))[:, 0]
    assert np.max(np.abs(got - ref)) < 2e-5


def test_a_training_run_of_a_few_episodes_writes_a_policy_the_controller_reads(tmp_path):
    _torch()
    from agents.med_policy import MedDaggerController
    from exo_env.med.env import MedSwingEnv
    from exo_env.paths import CONFIG_DIR
    from tools.med_dagger.train import main

    cfg = yaml.safe_load((CONFIG_DIR / "med_dagger.yaml").read_text(encoding="utf-8"))
    cfg["round0"]["episodes"], cfg["dagger"] = 3, {"rounds": 1, "episodes": 2}
    cfg["training"]["epochs"] = 2
    cfg["validation"].update(gaits=["sm2019_2014031_c4"], seeds=[100], z_ref=[0.7])
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(cfg))
    assert main(["--config", str(path), "--out", str(tmp_path / "run")]) == 0
    run = tmp_path / "run"
    for name in (
        "policy_weights.npz",
        "policy.json",
        "provenance.json",
        "config.yaml",
        "command.txt",
        "curves.csv",
        "curves.png",
    ):
        assert (run / name).is_file(), name
    prov = json.loads((run / "provenance.json").read_text())
    assert (
        prov["selected_on"]["gaits"] == ["sm2019_2014031_c4"] and "sm2019_2014004_c4" not in prov["tuned_on"]["gaits"]
    )
    # reproducible by seed: the same command again gives the same weights
    assert main(["--config", str(path), "--out", str(tmp_path / "again")]) == 0
    with np.load(run / "policy_weights.npz") as a, np.load(tmp_path / "again" / "policy_weights.npz") as b:
        assert sorted(a.files) == sorted(b.files) and all(np.array_equal(a[k], b[k]) for k in a.files)
    c = MedDaggerController(run)
    env = MedSwingEnv()
    obs, _ = env.reset(seed=0)
    c.reset(0, env.describe())
    u = c.act(obs)
    assert u.shape == (1,) and 0.0 <= float(u[0]) <= 5.0


def test_the_shipped_policy_is_registered_decides_with_numpy_and_lands_from_the_shipped_toe_off():
    from agents.med_policy import DAGGER_DIR, MedDaggerController
    from agents.registry import controller_entries
    from exo_env.med.env import MedSwingEnv

    (entry,) = [e for e in controller_entries() if e["name"] == "med-dagger"]
    assert entry["envs"] == ("med-swing",) and entry["provenance"]["selected_on"]["gaits"]
    assert not set(entry["provenance"]["tuned_on"]["gaits"]) & {"sm2019_2014004_c4", "sm2019_2014015_c5"}
    meta = json.loads((DAGGER_DIR / "policy.json").read_text())
    assert meta["expert"] == "nmpc-event-landing" and meta["algorithm"] == "dagger"
    env = MedSwingEnv(z_ref=0.7)
    c = MedDaggerController()
    obs, _ = env.reset(seed=0)
    c.reset(0, env.describe())
    torques = []
    while True:
        a = c.act(obs)
        torques.append(float(a[0]))
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    assert info["terminated_by"] == "heel_strike" and abs(info["z_hs"] - 0.7) <= 0.02
    assert all(0.0 <= u <= 5.0 for u in torques)
