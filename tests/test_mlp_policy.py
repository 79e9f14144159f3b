"""The shipped PPO policy without torch: its exported arrays (policy_weights.npz) and the numpy
forward pass against SB3's own torch policy, and the ``ppo`` controller in a process that
cannot import torch."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from agents.mlp_policy import WEIGHTS_FILE, MLPPolicy, export_weights, file_sha256
from agents.ppo_controller import DEFAULT_POLICY_DIR, GAITS_POLICY_DIR, PPOController, PPOGaitsController, load_actor
from exo_env.env import KneeExoEnv

ROOT = Path(__file__).resolve().parents[1]


# the shipped policies: controller class, and the gaits whose episodes supply real observations
# (ppo-gaits decides on many walkers: a train and a test walker besides the default gait)
POLICIES = {
    "ppo": (PPOController, [None]),
    "ppo-gaits": (PPOGaitsController, [None, "sm2019_2014029_c5", "sm2019_2014004_c4"]),
}


def _episode_observations(seed: int = 0, ctl: PPOController | None = None, gait: str | None = None) -> np.ndarray:
    """The observations of one nominal episode under a shipped policy (raw, as the env gives them)."""
    ctl = PPOController() if ctl is None else ctl
    kwargs = {"preview_steps": ctl.required_preview_steps, **ctl.required_env_options}
    env = KneeExoEnv(**kwargs, **({} if gait is None else {"gait": gait}))
    obs, _ = env.reset(seed=seed)
    ctl.reset(seed, env.describe())
    out = [obs]
    while True:
        obs, _, terminated, truncated, _ = env.step(ctl.act(obs))
        out.append(obs)
        if terminated or truncated:
            return np.array(out)


def _observations(n_around: int, n_uniform: int, seed: int = 0, name: str = "ppo") -> np.ndarray:
    """Raw observations: real episode states perturbed by up to one training standard deviation,
    and points drawn uniformly inside the observation space's box."""
    cls, gaits = POLICIES[name]
    ctl = cls()
    rng = np.random.default_rng(seed)
    real = np.concatenate([_episode_observations(s, ctl, g) for s in (0, 1) for g in gaits])
    std = np.sqrt(np.asarray(json.loads((ctl.policy_dir / "normalization.json").read_text())["obs_var"]))
    base = real[rng.integers(0, len(real), n_around)]
    scale = rng.choice([0.0, 0.05, 0.3, 1.0], size=(n_around, 1))
    around = base + scale * rng.normal(size=base.shape) * std
    space = KneeExoEnv(preview_steps=ctl.required_preview_steps, **ctl.required_env_options).observation_space
    uniform = rng.uniform(space.low, space.high, size=(n_uniform, space.shape[0]))
    return np.concatenate([real, around, uniform])


@pytest.mark.parametrize("name", sorted(POLICIES))
def test_numpy_actor_equals_sb3_deterministic_action_on_1e4_observations(name):
    """Action for action: the numpy forward pass (as ``PPOController.act`` takes it) against SB3's
    ``ActorCriticPolicy.predict(obs, deterministic=True)`` (torch) of the same zip."""
    pytest.importorskip("stable_baselines3")
    torch = pytest.importorskip("torch")
    from agents.ppo_controller import _load_policy_network, deterministic_action

    ctl = POLICIES[name][0]()
    raw = _observations(7000, 3500, name=name)
    assert len(raw) >= 10_000
    x = np.array([ctl.normalize(o) for o in raw])
    net = _load_policy_network(ctl.policy_dir / "policy.zip", x.shape[1], ctl.meta)
    want, _ = net.predict(x.astype(np.float32), deterministic=True)
    got = np.array([ctl.actor.deterministic(xi) for xi in x])  # one observation at a time, as in closed loop
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(ctl.actor.deterministic_batch(x), want)
    assert len(np.unique(want)) >= 5  # the observations exercise many of the force levels
    # the torch actor decided one observation at a time (the former controller path) agrees too
    np.testing.assert_array_equal([deterministic_action(net, xi, None) for xi in x[:2000]], want[:2000])
    # and the logits themselves agree to float32 rounding
    with torch.no_grad():
        xt = torch.as_tensor(x[:2000], dtype=torch.float32)
        logits = net.action_net(net.mlp_extractor.forward_actor(net.extract_features(xt, net.pi_features_extractor)))
    np.testing.assert_allclose(ctl.actor.logits(x[:2000]), logits.numpy(), rtol=0, atol=2e-5)
    # the controller's command is the level's valve command
    commands = np.asarray(ctl.meta["force_level_commands"])
    for o, k in zip(raw[:50], want[:50], strict=True):
        np.testing.assert_array_equal(ctl.act(o), commands[k])


def test_numpy_sampling_follows_sb3_distribution():
    """``PPOController.sample`` with a numpy generator draws from SB3's categorical distribution,
    reproducibly for a seed."""
    pytest.importorskip("stable_baselines3")
    torch = pytest.importorskip("torch")
    from agents.ppo_controller import _load_policy_network

    ctl = PPOController()
    raw = _episode_observations()
    net = _load_policy_network(DEFAULT_POLICY_DIR / "policy.zip", raw.shape[1], ctl.meta)
    x = np.array([ctl.normalize(o) for o in raw])
    with torch.no_grad():
        probs = net.get_distribution(torch.as_tensor(x, dtype=torch.float32)).distribution.probs.numpy()
    obs, p = raw[np.argmin(probs.max(axis=1))], probs[np.argmin(probs.max(axis=1))]  # the least decided state
    assert p.max() < 0.9
    commands = np.asarray(ctl.meta["force_level_commands"])
    n = 4000
    rng = np.random.default_rng(1)
    draws = [ctl.sample(obs, rng) for _ in range(n)]
    index = np.array([int(np.flatnonzero((commands == d).all(axis=1))[0]) for d in draws])
    freq = np.bincount(index, minlength=len(p)) / n
    assert np.all(np.abs(freq - p) <= 4 * np.sqrt(p * (1 - p) / n) + 1e-3), (freq, p)
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    np.testing.assert_array_equal([ctl.sample(obs, g1) for _ in range(20)], [ctl.sample(obs, g2) for _ in range(20)])


@pytest.mark.parametrize("policy_dir", [DEFAULT_POLICY_DIR, GAITS_POLICY_DIR], ids=["ppo", "ppo-gaits"])
def test_shipped_weights_come_from_the_shipped_zip(policy_dir):
    """The exported arrays are those of the shipped policy.zip (a stale export is refused)."""
    actor = MLPPolicy.load(policy_dir / WEIGHTS_FILE, None)
    assert actor.source_sha256 == file_sha256(policy_dir / "policy.zip")
    meta = json.loads((policy_dir / "policy.json").read_text())
    assert actor.net_arch == meta["net_arch"] and actor.activation == "tanh"
    assert actor.n_obs == len(meta["observation_names"]) and actor.n_logits == len(meta["force_level_commands"])


def _copy_policy(tmp_path: Path, *names: str) -> Path:
    d = tmp_path / "policy"
    d.mkdir()
    for name in names:
        (d / name).write_bytes((DEFAULT_POLICY_DIR / name).read_bytes())
    return d


def test_weights_file_checks(tmp_path):
    """A weights file of another zip, with pickled objects, wrong shapes or a wrong dtype is
    refused with the file named; without it and without torch the error says how to export."""
    d = _copy_policy(tmp_path, "policy.json", "normalization.json", "policy.zip", WEIGHTS_FILE)
    PPOController(d)  # the copy as shipped loads
    npz = d / WEIGHTS_FILE
    good = dict(np.load(npz, allow_pickle=False))

    (d / "policy.zip").write_bytes((d / "policy.zip").read_bytes() + b"\0")
    with pytest.raises(ValueError, match=rf"{WEIGHTS_FILE}: exported from another policy.zip"):
        PPOController(d)
    (d / "policy.zip").unlink()  # the arrays alone are enough

    np.savez(npz, **{**good, "action_bias": np.array([object()] * 16, dtype=object)})
    with pytest.raises(ValueError, match=rf"{WEIGHTS_FILE}: not a policy weights file.*allow_pickle"):
        PPOController(d)
    np.savez(npz, **{**good, "hidden_1_weight": good["hidden_1_weight"][:, :32]})
    with pytest.raises(ValueError, match=rf"{WEIGHTS_FILE}: layer 1 takes 32 inputs, layer 0 gives 64"):
        PPOController(d)
    np.savez(npz, **{**good, "action_weight": good["action_weight"][:8], "action_bias": good["action_bias"][:8]})
    with pytest.raises(ValueError, match=rf"{WEIGHTS_FILE}: not the weights of a \[64, 64\] policy.*8 logits"):
        PPOController(d)
    np.savez(npz, **{**good, "hidden_0_weight": good["hidden_0_weight"].astype(np.float64)})
    with pytest.raises(ValueError, match="must be float32"):
        PPOController(d)
    np.savez(npz, **{**good, "activation": np.array("relu")})
    with pytest.raises(ValueError, match="activation 'relu' unknown"):
        PPOController(d)
    npz.unlink()
    with pytest.raises(FileNotFoundError, match=rf"lacks {WEIGHTS_FILE} \(or policy.zip\)"):
        PPOController(d)


def test_without_weights_file_the_zip_needs_torch(tmp_path, monkeypatch):
    d = _copy_policy(tmp_path, "policy.json", "normalization.json", "policy.zip")
    monkeypatch.setitem(sys.modules, "torch", None)  # import torch now raises ImportError
    with pytest.raises(ImportError, match=rf"no {WEIGHTS_FILE}.*python -m agents.mlp_policy"):
        load_actor(d, 23, json.loads((d / "policy.json").read_text()))


def test_export_writes_the_actor_of_the_zip(tmp_path):
    """``export_weights`` (what ``exo train ppo`` and ``python -m agents.mlp_policy`` call) gives
    the shipped file's arrays again, loadable without pickle."""
    pytest.importorskip("torch")
    out = export_weights(DEFAULT_POLICY_DIR / "policy.zip", tmp_path / WEIGHTS_FILE, n_hidden=2)
    with np.load(out, allow_pickle=False) as a, np.load(DEFAULT_POLICY_DIR / WEIGHTS_FILE, allow_pickle=False) as b:
        assert sorted(a.files) == sorted(b.files)
        for k in a.files:
            np.testing.assert_array_equal(a[k], b[k])
    assert not list(tmp_path.glob(".*tmp*"))


NO_TORCH = """
import json, sys
sys.modules["torch"] = None  # as in a base install: import torch fails
sys.modules["stable_baselines3"] = None
try:
    import torch  # noqa: F401
except ImportError:
    pass
else:
    raise SystemExit("torch still importable")
import numpy as np
from exo_env.env import KneeExoEnv
from exo_harness.harness import make_controller, registered_controllers

assert "ppo" in registered_controllers(), registered_controllers()
env, ctl = KneeExoEnv(), make_controller("ppo")
obs, _ = env.reset(seed=SEED)
ctl.reset(SEED, env.describe())
observations, actions = [], []
for _ in range(120):
    action = ctl.act(obs)
    observations.append(obs.tolist()); actions.append(action.tolist())
    obs, _, terminated, truncated, _ = env.step(action)
    if terminated or truncated:
        break
loaded = sorted(
    m for m, v in sys.modules.items() if v is not None and m.split(".")[0] in ("torch", "stable_baselines3")
)
print(json.dumps({"observations": observations, "actions": actions, "loaded": loaded}))
"""


def test_ppo_runs_without_torch():
    """In a process where torch cannot be imported, ``ppo`` is registered (so ``exo compare``
    and ``make demo`` run it) and closes the loop; its commands are SB3's deterministic actions
    for the observations it saw."""
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torch")
    from agents.ppo_controller import _load_policy_network

    seed = 3
    code = textwrap.dedent(NO_TORCH).replace("SEED", str(seed))
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120, check=False
    )
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout.strip().splitlines()[-1])
    assert data["loaded"] == [] and len(data["actions"]) >= 100
    ctl = PPOController()
    net = _load_policy_network(DEFAULT_POLICY_DIR / "policy.zip", ctl.actor.n_obs, ctl.meta)
    x = np.array([ctl.normalize(np.asarray(o, dtype=np.float32)) for o in data["observations"]])
    want, _ = net.predict(x.astype(np.float32), deterministic=True)
    commands = np.asarray(ctl.meta["force_level_commands"])
    np.testing.assert_array_equal(np.array(data["actions"]), commands[want])


def test_compare_policy_without_weights_and_torch_says_how_to_export(tmp_path, monkeypatch, capsys):
    # scipy.signal is imported before torch is blocked: scipy's array-API layer looks torch up in
    # sys.modules and fails on the None below (a base install has no entry at all)
    import scipy.signal  # noqa: F401

    from exo_harness import cli

    d = _copy_policy(tmp_path, "policy.json", "normalization.json", "policy.zip")
    monkeypatch.setitem(sys.modules, "torch", None)  # find_spec("torch") is None, as in a base install
    argv = [
        "compare",
        "--controllers",
        "ppo",
        "--scenarios",
        "nominal",
        "--seeds",
        "1",
        "--no-figures",
        "--policy",
        str(d),
        "--out",
        str(tmp_path / "out"),
    ]
    assert cli.main(argv) == 2
    assert f"python -m agents.mlp_policy {d}" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_export_refuses_another_activation(tmp_path):
    """Only SB3's default tanh actor is exported: a zip whose policy_kwargs set an activation
    (or hide them in a pickle) is refused, named."""
    import zipfile

    pytest.importorskip("torch")
    src = zipfile.ZipFile(DEFAULT_POLICY_DIR / "policy.zip")
    data = json.loads(src.read("data"))
    for kwargs in (
        {"net_arch": [64, 64], "activation_fn": {":type:": "<class 'abc.ABCMeta'>"}},
        {":type:": "<class 'dict'>", ":serialized:": "gAWV"},
    ):
        data["policy_kwargs"] = kwargs
        z = tmp_path / "policy.zip"
        with zipfile.ZipFile(z, "w") as out:
            for item in src.infolist():
                out.writestr(item.filename, json.dumps(data) if item.filename == "data" else src.read(item.filename))
        with pytest.raises(ValueError, match=r"policy.zip: policy_kwargs .* only tanh actors are exported"):
            export_weights(z, tmp_path / WEIGHTS_FILE, n_hidden=2)
    assert not (tmp_path / WEIGHTS_FILE).exists()
