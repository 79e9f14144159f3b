"""Behaviour cloning (agents.bc) and the learning-from-demonstrations configuration (agents.bc_config)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agents.ppo_config import load_config

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[1]


def _policy(n_obs: int, n_act: int):
    from gymnasium import spaces
    from stable_baselines3.common.policies import ActorCriticPolicy

    torch.manual_seed(0)
    return ActorCriticPolicy(
        spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float32),
        spaces.Discrete(n_act),
        lr_schedule=lambda _: 0.0,
        net_arch=[16, 16],
    )


def _cross_entropy(policy, x: np.ndarray, y: np.ndarray) -> float:
    """-mean log π(y | x) through SB3's own distribution (independent of bc's loss code)."""
    with torch.no_grad():
        _, log_prob, _ = policy.evaluate_actions(torch.as_tensor(x), torch.as_tensor(y))
    return float(-log_prob.mean())


def test_cloning_fits_a_synthetic_expert_and_leaves_the_critic_alone():
    """Labels: which of 4 half-planes-by-angle a 2-D point lies in (a rule an MLP can learn).
    Cloning lowers the cross-entropy from ≈ ln 4 to far below, predicts most held-out labels,
    and does not touch the value network."""
    from agents.bc import clone

    torch.set_num_threads(1)  # a tiny network: more threads only synchronise
    rng = np.random.default_rng(0)
    x = rng.normal(size=(2000, 2)).astype(np.float32)
    y = ((np.arctan2(x[:, 1], x[:, 0]) + np.pi) // (np.pi / 2)).astype(np.int64) % 4
    policy = _policy(2, 4)
    value_before = [p.detach().clone() for p in policy.mlp_extractor.value_net.parameters()]
    before = _cross_entropy(policy, x, y)
    history = clone(policy, x[:1500], y[:1500], epochs=12, batch_size=100, learning_rate=1e-2, seed=0)
    after = _cross_entropy(policy, x[1500:], y[1500:])
    assert abs(before - np.log(4)) < 0.2
    assert after < 0.5 * before
    assert history[-1]["train_ce"] < history[0]["train_ce"]
    with torch.no_grad():
        pred = policy.action_net(policy.mlp_extractor.forward_actor(torch.as_tensor(x[1500:]))).argmax(1).numpy()
    assert np.mean(pred == y[1500:]) > 0.85
    for a, b in zip(value_before, policy.mlp_extractor.value_net.parameters()):
        assert torch.equal(a, b)


def test_clone_rejects_mismatched_data():
    from agents.bc import clone

    with pytest.raises(ValueError, match="equal length"):
        clone(_policy(2, 4), np.zeros((3, 2)), np.zeros(2, dtype=np.int64), 1, 2, 1e-3, 0)


def test_frozen_statistics_do_not_move():
    from agents.bc import frozen_statistics

    x = np.random.default_rng(1).normal(3.0, 2.0, size=(500, 3))
    rms = frozen_statistics(x)
    mean, var = rms.mean.copy(), rms.var.copy()
    np.testing.assert_allclose(mean, np.mean(x, axis=0))
    np.testing.assert_allclose(var, np.var(x, axis=0))
    rms.update(np.full((10, 3), 100.0))
    np.testing.assert_array_equal(rms.mean, mean)
    np.testing.assert_array_equal(rms.var, var)


def _config(tmp_path: Path, replace: tuple[str, str] | None = None, append: str = "") -> Path:
    text = (ROOT / "configs" / "ppo_gaits_bc.yaml").read_text()
    if replace is not None:
        assert replace[0] in text
        text = text.replace(replace[0], replace[1])
    path = tmp_path / "c.yaml"
    path.write_text(text + append)
    return path


def test_shipped_config_loads_with_its_sections():
    cfg = load_config(ROOT / "configs" / "ppo_gaits_bc.yaml")
    assert cfg.demonstrations["expert"] == "mpc-long"
    assert cfg.bc["value_pretrain_steps"] < cfg.total_timesteps
    assert load_config(ROOT / "configs" / "ppo_gaits.yaml").demonstrations is None


def test_the_experts_name_is_checked_with_the_trainers_factory_before_anything_is_built(tmp_path):
    """The expert is found through the factory the trainer is given (exo train passes the
    harness's registry): an unknown name fails at the start, naming the file and the key, and
    a configuration with demonstrations but no factory says what it needs."""
    from agents.ppo import train
    from exo_harness.harness import make_controller

    bad = tmp_path / "bad.yaml"
    bad.write_text(
        (ROOT / "configs" / "ppo_gaits_bc.yaml").read_text().replace("expert: mpc-long", "expert: mpc-longer")
    )
    out = tmp_path / "run"
    with pytest.raises(ValueError, match=r"bad\.yaml: demonstrations\.expert: unknown controller 'mpc-longer'"):
        train(bad, out, progress=False, make_controller=make_controller)
    with pytest.raises(ValueError, match=r"ppo_gaits_bc\.yaml: demonstrations need a factory of the expert 'mpc-long'"):
        train(ROOT / "configs" / "ppo_gaits_bc.yaml", out, progress=False)
    assert not out.exists()


@pytest.mark.parametrize(
    ("replace", "error"),
    [
        (("perturb_probability: 0.1", "perturb_probability: 1.5"), r"demonstrations\.perturb_probability must be"),
        (("perturb_span: 2", "perturb_span: 0"), r"demonstrations\.perturb_span must be an integer >= 1"),
        (("steps_per_env: 8000", "steps_per_env: 8000.5"), r"demonstrations\.steps_per_env must be an integer"),
        (("expert_params: {}", "expert_params: 3"), r"demonstrations\.expert_params must be a mapping"),
        (("epochs: 30", "epochs: 0"), r"bc\.epochs must be an integer >= 1"),
        (("learning_rate: 0.001", "learning_rate: -1"), r"bc\.learning_rate must be a number"),
        (("validation_fraction: 0.1", "validation_fraction: 1.0"), r"bc\.validation_fraction must be a number"),
        (
            ("value_pretrain_steps: 131072", "value_pretrain_stepz: 5"),
            r"bc: unknown key\(s\) \['value_pretrain_stepz'\]",
        ),
        (("dagger_iterations: 2", "daggers: 2"), r"demonstrations: unknown key\(s\) \['daggers'\]"),
        (
            ("action_space: force-levels", "action_space: multidiscrete"),
            r"'demonstrations' needs action_space: force-levels",
        ),
    ],
)
def test_bad_fields_are_named(tmp_path, replace, error):
    with pytest.raises(ValueError, match=r"c\.yaml: " + error):
        load_config(_config(tmp_path, replace))


def test_bc_without_demonstrations_is_an_error(tmp_path):
    text = (ROOT / "configs" / "ppo_gaits.yaml").read_text() + "\nbc:\n  epochs: 3\n"
    path = tmp_path / "c.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"c\.yaml: 'bc' needs a 'demonstrations' section"):
        load_config(path)


def test_a_resumed_run_counts_the_ppo_stage_over_all_its_parts(tmp_path, monkeypatch):
    """stages.ppo_wall_s and value_pretrain_wall_s are run times across a resume, not the last part's."""
    import json

    import yaml

    from agents.manifest import KEY_ENV
    from agents.ppo import train

    monkeypatch.setenv(KEY_ENV, str(tmp_path / "checkpoint.key"))
    cfg = yaml.safe_load((ROOT / "configs" / "ppo_gaits_bc.yaml").read_text())
    cfg.update(n_envs=2, n_threads=1, total_timesteps=256, checkpoint_every=128)
    cfg["env"]["randomize"]["gaits"] = cfg["env"]["randomize"]["gaits"][:1]
    cfg["demonstrations"].update(n_envs=2, steps_per_env=32, dagger_iterations=0)
    cfg["bc"].update(epochs=1, batch_size=32, value_pretrain_steps=128)
    cfg["ppo"].update(n_steps=64, batch_size=64, n_epochs=1, net_arch=[16, 16])
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text(yaml.safe_dump(cfg))
    cfg["total_timesteps"] = 512
    second.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"

    from exo_harness.harness import make_controller

    train(first, out, progress=False, make_controller=make_controller)
    meta1 = json.loads((out / "policy.json").read_text())
    pre = json.loads((out / "pretrain.json").read_text())
    s1 = meta1["stages"]
    # PPO began after the pretraining; the actor was unfrozen within this part
    assert 0 < pre["ppo_start_wall_s"] < meta1["wall_time_s"]
    assert pre["time_split"]["value_pretrain_wall_s"] == s1["value_pretrain_wall_s"]
    assert 0 < s1["value_pretrain_wall_s"] <= s1["ppo_wall_s"]
    assert s1["ppo_wall_s"] == pytest.approx(meta1["wall_time_s"] - pre["ppo_start_wall_s"], abs=0.05)

    train(second, out, resume=True, progress=False, make_controller=make_controller)
    meta2 = json.loads((out / "policy.json").read_text())
    s2 = meta2["stages"]
    assert meta2["num_timesteps"] >= 512
    assert s2["ppo_wall_s"] > s1["ppo_wall_s"]  # both parts
    assert s2["ppo_wall_s"] == pytest.approx(meta2["wall_time_s"] - pre["ppo_start_wall_s"], abs=0.05)
    assert s2["value_pretrain_wall_s"] == s1["value_pretrain_wall_s"]  # ended in the first part, kept
    assert s2["fine_tune_wall_s"] == pytest.approx(s2["ppo_wall_s"] - s2["value_pretrain_wall_s"], abs=0.011)
    assert s2["demonstrations_wall_s"] == s1["demonstrations_wall_s"]
