"""PPO training infrastructure: config validation, a tiny run with checkpoints and resume,
and the trained controller against SB3's own deterministic predict."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

from agents.ppo import train  # noqa: E402
from agents.ppo_checkpoints import latest_checkpoint  # noqa: E402
from agents.ppo_config import load_config  # noqa: E402
from agents.ppo_controller import PPOController  # noqa: E402
from exo_env.env import KneeExoEnv  # noqa: E402

SHIPPED = Path(__file__).resolve().parents[1] / "configs" / "ppo.yaml"


@pytest.fixture(scope="module", autouse=True)
def checkpoint_key(tmp_path_factory):
    """The checkpoint-signing key of these tests' runs (not the account's own)."""
    from agents.manifest import KEY_ENV

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(KEY_ENV, str(tmp_path_factory.mktemp("key") / "checkpoint.key"))
        yield


def tiny_config(tmp: Path, action_space: str = "multidiscrete", total: int = 512, **top) -> Path:
    """The shipped configuration scaled down to a few hundred steps of a [16, 16] network: enough
    for checkpoints, resumes and the controller's mechanics, not for learning anything."""
    cfg = yaml.safe_load(SHIPPED.read_text())
    cfg.update(n_envs=2, n_threads=1, action_space=action_space, total_timesteps=total, checkpoint_every=128)
    # one intra-op thread: the network is tiny, and torch's default (a thread per core) only
    # competes with the other test processes for the same cores
    cfg["torch_threads"] = 1
    cfg["ppo"].update(n_steps=64, batch_size=64, n_epochs=2, net_arch=[16, 16])
    cfg.update(top)
    path = tmp / f"ppo_{action_space}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_shipped_config_is_valid():
    cfg = load_config(SHIPPED)
    assert cfg.n_envs == 16
    assert cfg.env["randomize"]["cadence"] == [0.87, 1.15]
    assert cfg.action_space in ("multidiscrete", "force-levels")


@pytest.mark.parametrize("where", ["top", "ppo", "env", "randomize"])
def test_unknown_config_key_is_named(tmp_path, where):
    cfg = yaml.safe_load(SHIPPED.read_text())
    target = {"top": cfg, "ppo": cfg["ppo"], "env": cfg["env"], "randomize": cfg["env"]["randomize"]}[where]
    target["learning_rat"] = 1e-3
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="learning_rat"):
        load_config(path)


def test_bad_value_is_named(tmp_path):
    path = tiny_config(tmp_path, action_space="continuous")
    with pytest.raises(ValueError, match="action_space"):
        load_config(path)
    cfg = yaml.safe_load(SHIPPED.read_text())
    cfg["env"]["randomize"]["cadence"] = [1.2, 0.9]
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="cadence"):
        load_config(tmp_path / "bad.yaml")
    cfg = yaml.safe_load(SHIPPED.read_text())
    cfg["env"]["noise"] = "huge"
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="env.*huge"):
        load_config(tmp_path / "bad.yaml")
    cfg = yaml.safe_load(SHIPPED.read_text())
    cfg["ppo"]["n_steps"] = 0
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="ppo.n_steps"):
        load_config(tmp_path / "bad.yaml")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ppo")
    cfg = tiny_config(tmp, total=256)
    out = tmp / "run"
    train(cfg, out, progress=False)
    return tmp, cfg, out


def test_train_checkpoints_and_resume(trained):
    tmp, cfg, out = trained
    for name in (
        "policy.zip",
        "normalization.json",
        "vecnormalize.pkl",
        "policy.json",
        "config.yaml",
        "command.txt",
        "progress.csv",
    ):
        assert (out / name).is_file(), name
    assert (out / "config.yaml").read_text() == cfg.read_text()
    first = latest_checkpoint(out)
    assert first is not None and first[2] >= 256
    meta = json.loads((out / "policy.json").read_text())
    assert meta["num_timesteps"] == first[2] and meta["wall_time_s"] > 0
    # the time split: rollouts and updates both took time, and together no more than the run
    split = meta["time_split"]
    assert split["rollout_wall_s"] > 0 and split["update_wall_s"] > 0
    assert split["rollout_wall_s"] + split["update_wall_s"] <= meta["wall_time_s"] + 0.05
    assert meta["observation_names"] == list(KneeExoEnv().observation_names)

    # a fresh run refuses a directory with checkpoints; resume continues the same run
    with pytest.raises(FileExistsError):
        train(cfg, out, progress=False)
    other = tmp / "other.yaml"
    other.write_text(cfg.read_text().replace("ent_coef: 0.01", "ent_coef: 0.02"))
    with pytest.raises(ValueError, match="ppo.ent_coef"):
        train(other, out, resume=True, progress=False)
    # same configuration, larger total: the run continues from its checkpoint
    longer = tmp / "longer.yaml"
    longer.write_text(cfg.read_text().replace("total_timesteps: 256", "total_timesteps: 512"))
    train(longer, out, resume=True, progress=False)
    assert (out / "config.yaml").read_text() == longer.read_text()
    second = latest_checkpoint(out)
    assert second[2] >= 512 > first[2]
    meta2 = json.loads((out / "policy.json").read_text())
    assert meta2["num_timesteps"] == second[2] and meta2["wall_time_s"] > meta["wall_time_s"]
    assert (out / "training_curve.png").is_file()
    assert list(out.glob("progress_until_*.csv"))  # the first part of the log was kept


def test_learning_rate_decays_linearly_to_its_final_value_after_a_resume(tmp_path):
    """``learning_rate_final``: SB3 logs the step size of every update; it must be the straight
    line from learning_rate at step 0 to learning_rate_final at total_timesteps, evaluated at the
    run's step count. Here a run trained at a constant step size is resumed with the decay (the
    step size may change on resume): before the resume constant, after it on the line."""
    import csv

    lr0, lr1, total = 1e-3, 2e-4, 768
    half = tiny_config(tmp_path, total=384)
    cfg = yaml.safe_load(half.read_text())
    cfg["ppo"]["learning_rate"] = lr0
    half.write_text(yaml.safe_dump(cfg))
    cfg["ppo"]["learning_rate_final"], cfg["total_timesteps"] = lr1, total
    decay = tmp_path / "decay.yaml"
    decay.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    train(half, out, progress=False)
    train(decay, out, resume=True, progress=False)
    rows = []
    for log in sorted(out.glob("progress*.csv")):
        with open(log) as f:
            rows += [r for r in csv.DictReader(f) if r.get("train/learning_rate")]
    steps = np.array([float(r["time/total_timesteps"]) for r in rows])
    lrs = np.array([float(r["train/learning_rate"]) for r in rows])
    assert len(rows) >= 4 and steps.max() >= total
    # SB3 writes an update's values into the next rollout's row: that update ran at steps - rollout
    at = steps - 2 * 64  # rollout = n_envs * n_steps
    first = steps <= 384
    assert first.any() and (~first).any()
    assert np.allclose(lrs[first], lr0, rtol=1e-6)
    assert np.allclose(lrs[~first], lr0 + (lr1 - lr0) * at[~first] / total, rtol=1e-6)


def test_learning_rate_final_above_the_start_is_named(tmp_path):
    path = tiny_config(tmp_path)
    cfg = yaml.safe_load(path.read_text())
    cfg["ppo"]["learning_rate_final"] = 0.01  # above learning_rate: not a decay
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="ppo.learning_rate_final"):
        load_config(path)


def test_resume_refuses_checkpoint_files_it_did_not_write(tmp_path, trained):
    """A checkpoint pickle swapped for a crafted one is refused by name before it is unpickled
    (its payload never runs), also when the manifest's hashes are rewritten to match."""
    import hashlib
    import pickle

    from agents.manifest import UntrustedFileError

    _, cfg, run = trained
    marker = tmp_path / "code-was-run"

    class Payload:
        def __reduce__(self):
            return (marker.mkdir, ())

    for forge_hashes in (False, True):
        copy = tmp_path / f"run-{forge_hashes}"
        shutil.copytree(run, copy)
        _, pkl, _ = latest_checkpoint(copy)
        pkl.write_bytes(pickle.dumps(Payload()))
        if forge_hashes:
            man = pkl.with_name(pkl.stem + ".manifest.json")
            data = json.loads(man.read_text())
            data["files"][pkl.name] = hashlib.sha256(pkl.read_bytes()).hexdigest()
            man.write_text(json.dumps(data))
        with pytest.raises(UntrustedFileError, match="not signed" if forge_hashes else rf"{pkl.name}: SHA-256 differs"):
            train(cfg, copy, resume=True, progress=False)
        assert not marker.exists()
    # the final policy's files are listed in a signed manifest too (for whoever unpickles them)
    from agents.manifest import verify_manifest

    verify_manifest(
        run / "policy.manifest.json",
        [run / n for n in ("policy.zip", "policy_weights.npz", "vecnormalize.pkl", "policy.json")],
    )


@pytest.mark.parametrize("action_space", ["multidiscrete", "force-levels"])
def test_controller_matches_predict(tmp_path, trained, action_space):
    from stable_baselines3 import PPO

    if action_space == "multidiscrete":
        out = trained[2]
    else:
        out = tmp_path / "run"
        train(tiny_config(tmp_path, action_space=action_space, total=128), out, progress=False)
    ctrl = PPOController(out)
    assert ctrl.name == "ppo" and ctrl.required_preview_steps == 2
    env = KneeExoEnv(preview_steps=ctrl.required_preview_steps)
    ctrl.reset(0, env.describe())
    model = PPO.load(out / "policy.zip", device="cpu")
    commands = env.plant.levels.commands
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    raw = [obs] + [obs + rng.normal(0, 0.5, obs.shape).astype(np.float32) for _ in range(15)]
    for o in raw:
        want, _ = model.predict(ctrl.normalize(o).astype(np.float32), deterministic=True)
        if action_space == "force-levels":
            want = commands[int(want)]
        got = ctrl.act(o)
        assert got.shape == (4,) and got.dtype.kind == "i"
        np.testing.assert_array_equal(got, want)
    # the saved statistics are applied (not the identity): an independent recomputation
    import pickle

    stats = pickle.loads((out / "vecnormalize.pkl").read_bytes())
    expect = np.clip((obs - stats.obs_rms.mean) / np.sqrt(stats.obs_rms.var + stats.epsilon), -10, 10)
    np.testing.assert_allclose(ctrl.normalize(obs), expect, rtol=1e-12)
    assert not np.allclose(expect, obs)


def test_sampled_commands_follow_the_policy_distribution(trained):
    """``PPOController.sample`` (the benchmark's policy workload) draws from SB3's own action
    distribution, reproducibly for a seeded generator."""
    import torch
    from stable_baselines3 import PPO

    out = trained[2]  # MultiDiscrete: one Bernoulli-like choice per chamber
    ctrl = PPOController(out)
    env = KneeExoEnv(preview_steps=ctrl.required_preview_steps)
    ctrl.reset(0, env.describe())
    obs, _ = env.reset(seed=3)
    model = PPO.load(out / "policy.zip", device="cpu")
    with torch.no_grad():
        dist = model.policy.get_distribution(torch.as_tensor(ctrl.normalize(obs), dtype=torch.float32)[None])
    p_high = np.array([float(d.probs[0, 1]) for d in dist.distribution])
    n = 4000
    g = torch.Generator().manual_seed(1)
    draws = np.array([ctrl.sample(obs, g) for _ in range(n)])
    freq = draws.mean(axis=0)
    assert np.all(np.abs(freq - p_high) <= 4 * np.sqrt(p_high * (1 - p_high) / n) + 1e-3), (freq, p_high)
    g1, g2 = torch.Generator().manual_seed(5), torch.Generator().manual_seed(5)
    np.testing.assert_array_equal([ctrl.sample(obs, g1) for _ in range(20)], [ctrl.sample(obs, g2) for _ in range(20)])


def test_mismatched_observations_rejected(tmp_path, trained):
    out = tmp_path / "policy"
    shutil.copytree(trained[2], out, ignore=shutil.ignore_patterns("checkpoints"))
    meta = json.loads((out / "policy.json").read_text())
    meta["observation_names"] = [n.replace("shank_rate", "shank_speed") for n in meta["observation_names"]]
    (out / "policy.json").write_text(json.dumps(meta))
    ctrl = PPOController(out)
    with pytest.raises(ValueError, match="observation_names.*shank_rate"):
        ctrl.reset(0, KneeExoEnv().describe())
    # an environment with another preview length has other observations too
    ok = PPOController(trained[2])
    with pytest.raises(ValueError, match="observation_names"):
        ok.reset(0, KneeExoEnv(preview_steps=3).describe())


def test_controller_loads_no_pickle(tmp_path, trained):
    """The controller needs no pickle (vecnormalize.pkl may be absent) and, without the exported
    policy_weights.npz, refuses a policy.pth that is anything but tensors, without running it;
    wrong weights are named."""
    import io
    import zipfile

    import torch

    out = tmp_path / "policy"
    shutil.copytree(
        trained[2], out, ignore=shutil.ignore_patterns("checkpoints", "vecnormalize.pkl", "policy_weights.npz")
    )
    env = KneeExoEnv()
    obs, _ = env.reset(seed=0)
    ctrl = PPOController(out)
    ctrl.reset(0, env.describe())
    np.testing.assert_array_equal(ctrl.act(obs), PPOController(trained[2]).act(obs))

    marker = tmp_path / "code-was-run"

    class Payload:
        def __reduce__(self):
            return (marker.mkdir, ())

    def replace_weights(state) -> None:
        src = zipfile.ZipFile(trained[2] / "policy.zip")
        buf = io.BytesIO()
        torch.save(state, buf)
        with zipfile.ZipFile(out / "policy.zip", "w") as z:
            for item in src.infolist():
                z.writestr(item, buf.getvalue() if item.filename == "policy.pth" else src.read(item.filename))

    replace_weights({"weights": Payload()})
    with pytest.raises(ValueError, match="policy.zip"):
        PPOController(out)
    assert not marker.exists()
    replace_weights({"mlp_extractor.policy_net.0.weight": torch.zeros(3, 3)})
    with pytest.raises(ValueError, match=r"policy.zip: not the weights of a \[16, 16\] policy"):
        PPOController(out)


def test_missing_policy_says_how_to_train(tmp_path):
    with pytest.raises(FileNotFoundError, match="train"):
        PPOController(tmp_path / "nothing")


def test_interrupt_writes_checkpoint_and_resumes(tmp_path, monkeypatch):
    from stable_baselines3.common.callbacks import BaseCallback

    import agents.ppo as ppo

    class Interrupt(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps >= 100:
                raise KeyboardInterrupt
            return True

    real = ppo._callbacks
    monkeypatch.setattr(ppo, "_callbacks", lambda *a: real(*a) + [Interrupt()])
    cfg = tiny_config(tmp_path, total=256, checkpoint_every=10_000)  # no periodic checkpoint before 100
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        train(cfg, out, progress=False)
    ckpt = latest_checkpoint(out)
    assert ckpt is not None and ckpt[2] == 100  # 2 envs x 50 vector steps
    assert not (out / "policy.zip").exists()
    assert not list((out / "checkpoints").glob(".*tmp*"))  # no temporary files left behind
    monkeypatch.setattr(ppo, "_callbacks", real)
    train(cfg, out, resume=True, progress=False)
    assert json.loads((out / "policy.json").read_text())["num_timesteps"] >= 256


def test_same_seed_same_policy(tmp_path):
    import torch

    cfg = tiny_config(tmp_path, total=128)
    a, b = tmp_path / "a", tmp_path / "b"
    train(cfg, a, progress=False)
    train(cfg, b, progress=False)
    from stable_baselines3 import PPO

    pa, pb = (PPO.load(d / "policy.zip", device="cpu").policy.state_dict() for d in (a, b))
    assert all(torch.equal(pa[k], pb[k]) for k in pa)
    # a different seed trains a different policy
    c = tmp_path / "c"
    train(tiny_config(tmp_path, total=128, seed=1), c, progress=False)
    pc = PPO.load(c / "policy.zip", device="cpu").policy.state_dict()
    assert not all(torch.equal(pa[k], pc[k]) for k in pa)


def test_command_line(tmp_path, capsys):
    from agents.ppo import main

    cfg = tiny_config(tmp_path, total=128)
    assert main(["--config", str(cfg), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    assert "policy.zip" in capsys.readouterr().out
    assert (tmp_path / "run" / "policy.json").is_file()


def test_quiet_training_prints_no_table(tmp_path, capsys):
    from agents.ppo import main

    cfg = tiny_config(tmp_path, total=128)
    assert main(["--config", str(cfg), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert "time/" not in captured.out + captured.err and "rollout/" not in captured.out + captured.err
    assert (tmp_path / "run" / "progress.csv").is_file()  # the CSV log is still written


def test_batch_size_larger_than_rollout_rejected(tmp_path):
    cfg = yaml.safe_load(tiny_config(tmp_path).read_text())
    cfg["ppo"]["batch_size"] = cfg["ppo"]["n_steps"] * cfg["n_envs"] + 1
    path = tmp_path / "big_batch.yaml"
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match=r"big_batch\.yaml.*batch_size.*rollout"):
        load_config(path)


def test_exo_compare_evaluates_a_trained_policy(tmp_path, trained, capsys):
    """``exo compare --policy DIR`` runs that policy as ``ppo`` through the harness."""
    import json

    from exo_harness import cli

    _, _, run = trained
    out = tmp_path / "cmp"
    argv = [
        "compare",
        "--controllers",
        "ppo",
        "--scenarios",
        "no-grf",
        "--seeds",
        "1",
        "--jobs",
        "1",
        "--no-figures",
        "--policy",
        str(run),
        "--out",
        str(out),
    ]
    assert cli.main(argv) == 0
    summary = json.loads((out / "aggregate.json").read_text())
    assert summary["settings"]["controller_params"] == {"ppo": {"policy_dir": str(run)}}
    (record,) = json.loads((out / "summary.json").read_text())
    assert record["controller"] == "ppo" and record["n_steps"] > 0
    assert record["config"]["controller_params"] == {"policy_dir": str(run)}
    capsys.readouterr()
    assert cli.main(argv[:-4] + ["--policy", str(tmp_path / "none"), "--out", str(tmp_path / "x")]) == 2
    assert "no policy.json there" in capsys.readouterr().err


def test_shipped_policy_loads_acts_validly_and_matches_its_config():
    """The policy in agents/policies/ppo: loads, acts with valid valve commands on the default
    environment, and was trained with exactly the shipped configs/ppo.yaml."""
    import hashlib
    import json
    from pathlib import Path

    from agents.ppo_controller import DEFAULT_POLICY_DIR, PPOController
    from exo_env.env import KneeExoEnv

    meta = json.loads((DEFAULT_POLICY_DIR / "policy.json").read_text())
    config = Path(__file__).resolve().parents[1] / "configs" / "ppo.yaml"
    assert meta["config_sha256"] == hashlib.sha256(config.read_bytes()).hexdigest()
    env = KneeExoEnv()
    ctl = PPOController()
    obs, _ = env.reset(seed=0)
    ctl.reset(0, env.describe())
    for _ in range(30):
        action = ctl.act(obs)
        assert action.shape == (4,) and env.action_space.contains(action)
        obs, _, terminated, truncated, _ = env.step(action)
        assert not terminated


def test_progress_bar_or_plain_progress_lines(tmp_path, capsys, monkeypatch):
    """With tqdm and rich SB3's progress bar runs; without them, one plain line per ~5 %."""
    import agents.ppo as ppo

    pytest.importorskip("tqdm")
    pytest.importorskip("rich")
    train(tiny_config(tmp_path, total=128), tmp_path / "bar", progress=True)
    assert "%  128/128 steps" not in capsys.readouterr().out
    monkeypatch.setattr(ppo, "_rich_progress_available", lambda: False)
    train(tiny_config(tmp_path, total=128), tmp_path / "plain", progress=True)
    assert "100.0 %  128/128 steps" in capsys.readouterr().out


def test_tensorboard_log_when_installed(tmp_path):
    """With tensorboard installed the run also writes TensorBoard event files."""
    pytest.importorskip("tensorboard", reason="TensorBoard logging is the optional extra: pip install '.[tensorboard]'")
    out = tmp_path / "run"
    train(tiny_config(tmp_path, total=128), out, progress=False)
    assert list(out.glob("events.out.tfevents.*")), sorted(p.name for p in out.iterdir())


def test_shipped_policy_reproduces_its_documented_results():
    """The harness, run again on the shipped policy (nominal, seeds 0-4), gives the numbers in
    agents/policies/ppo/results.md (Table 5.1): the shipped results cannot go stale silently."""
    import re

    from agents.ppo_controller import DEFAULT_POLICY_DIR
    from exo_harness.harness import RunSpec, run_many
    from exo_harness.knee_exo import SCENARIOS

    text = (DEFAULT_POLICY_DIR / "results.md").read_text()
    table = text[text.index("**scenario `nominal`**") :]
    header = next(line for line in table.splitlines() if line.startswith("| Parameter"))
    col = [c.strip() for c in header.split("|")].index("`ppo`")

    def documented(row: str) -> float:
        line = next(line for line in table.splitlines() if line.startswith(f"| {row} |"))
        return float(re.match(r"\s*([-\d.]+)", line.split("|")[col]).group(1))

    outcomes = run_many(
        [RunSpec("ppo", SCENARIOS["nominal"], s, keep_trace=False) for s in range(5)], jobs=1, progress=None
    )
    metrics = [o.record["metrics"] for o in outcomes]
    assert np.mean([m["e_pos_rms_deg"] for m in metrics]) == pytest.approx(documented("e_φ2,rms"), abs=0.006)
    assert np.mean([m["energy_in_j"] for m in metrics]) == pytest.approx(documented("E_in(end)"), abs=0.006)
    assert np.mean([m["n_force_switches"] for m in metrics]) == pytest.approx(documented("n_F,sw(end)"), abs=0.06)
