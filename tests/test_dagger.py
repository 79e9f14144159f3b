"""The dagger controller (agents/dagger.py) and its training (tools/dagger): the features' memory,
the numpy forward pass against torch's, the hysteresis, the shipped policy in the environment and a
tiny training run."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from agents import dagger as D

NAMES = (
    "shank_angle",
    "shank_rate",
    "shank_angle_ref",
    "shank_rate_ref",
    "knee_angle",
    "knee_rate",
    "ext_torque",
    "valve_a",
    "valve_b",
    "valve_c",
    "valve_d",
    "phase_sin",
)
# all 16 commands of two rails, in an order of our own (the policy's level order is the table's)
COMMANDS = np.array(
    [[(k >> 3) & 1, (k >> 2) & 1, (k >> 1) & 1, k & 1] for k in (5, 0, 15, 9, 3, 12, 6, 10, 1, 2, 4, 7, 8, 11, 13, 14)]
)


def _observations(n: int, names=NAMES, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """``n`` made-up observations (rows, in ``names``' order) and the level of each one's valves."""
    rng = np.random.default_rng(seed)
    levels = rng.integers(0, 16, n)
    obs = np.zeros((n, len(names)), dtype=np.float32)
    for k in range(n):
        row = {name: rng.normal() for name in names}
        row.update(zip(("valve_a", "valve_b", "valve_c", "valve_d"), COMMANDS[levels[k]]))
        obs[k] = [row[name] for name in names]
    return obs, levels


def test_the_memory_holds_the_hand_computed_differences_and_the_previous_levels():
    obs, levels = _observations(9)
    b = D.FeatureBuilder(NAMES, COMMANDS, 2)
    b.reset(SimpleNamespace(angle_std_rad=0.01, rate_std_rad_s=0.02, torque_std_nm=0.3))
    ix = {n: i for i, n in enumerate(NAMES)}
    o = obs.astype(np.float64)
    sig = np.stack(
        [
            o[:, ix["shank_angle"]] - o[:, ix["shank_angle_ref"]],
            o[:, ix["shank_rate"]] - o[:, ix["shank_rate_ref"]],
            o[:, ix["ext_torque"]],
            o[:, ix["knee_angle"]],
            o[:, ix["knee_rate"]],
        ],
        axis=1,
    )
    names = b.names
    for k in range(len(obs)):
        f = dict(zip(names, b.features(obs[k])))
        assert [f[f"obs:{n}"] for n in NAMES] == pytest.approx(o[k])
        for s, stem in enumerate(D.SIGNALS):
            assert f[stem] == pytest.approx(sig[k, s])
            for j in D.MEMORY_LAGS:  # before the episode's start the first value stands in
                assert f[f"d{j}:{stem}"] == pytest.approx(sig[k, s] - sig[max(k - j, 0), s], abs=1e-12)
        prev2 = levels[k - 1] if k else levels[0]
        assert [f[f"level_prev1:{m}"] for m in range(16)] == [float(m == levels[k]) for m in range(16)]
        assert [f[f"level_prev2:{m}"] for m in range(16)] == [float(m == prev2) for m in range(16)]
        assert [f[f"noise:{x}"] for x in D.NOISE_FIELDS] == [0.01, 0.02, 0.3]
        assert b.previous_level == levels[k]
    # a new episode forgets the last one's past
    b.reset(None)
    f = dict(zip(names, b.features(obs[5])))
    assert all(f[f"d{j}:{s}"] == 0.0 for j in D.MEMORY_LAGS for s in D.SIGNALS)


def test_entries_are_found_by_name_whatever_the_observation_order():
    order = NAMES[::-1]
    obs, _ = _observations(7)
    shuffled = obs[:, [NAMES.index(n) for n in order]]
    a, b = D.FeatureBuilder(NAMES, COMMANDS, 2), D.FeatureBuilder(order, COMMANDS, 2)
    a.reset(None), b.reset(None)
    n_obs = len(NAMES)
    for k in range(len(obs)):
        assert np.array_equal(a.features(obs[k])[n_obs:], b.features(shuffled[k])[n_obs:])
    with pytest.raises(ValueError, match="lacks"):
        D.FeatureBuilder(NAMES[1:], COMMANDS, 2)


def test_the_numpy_forward_pass_equals_torchs_on_the_same_weights(tmp_path):
    torch = pytest.importorskip("torch")
    from tools.dagger import net as N

    net = N.build(40, (64, 32), 16, seed=1)
    layers = N.layers_of(net)
    x = np.random.default_rng(0).normal(size=(500, 40)).astype(np.float32)
    with torch.no_grad():
        want = net(torch.from_numpy(x)).numpy()
    got = D.relu_mlp_logits(layers, x)
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
    assert np.array_equal(got.argmax(1), want.argmax(1))
    # and through the weights file (arrays only)
    D.write_weights(tmp_path / "w.npz", layers)
    np.testing.assert_array_equal(D.relu_mlp_logits(D.load_layers(tmp_path / "w.npz"), x), got)


def test_the_compiled_decision_equals_torchs_forward_pass_of_the_standardised_features():
    torch = pytest.importorskip("torch")
    from tools.dagger import net as N

    net = N.build(40, (64, 32), 16, seed=2)
    layers = N.layers_of(net)
    rng = np.random.default_rng(1)
    mean, std = rng.normal(size=40), rng.uniform(0.1, 3.0, size=40)
    wts = tuple(np.ascontiguousarray(w.T) for w, _ in layers)
    bs = tuple(b for _, b in layers)
    bufs = tuple(np.zeros(n, dtype=np.float32) for n in (40, 64, 32, 16))
    for _ in range(200):
        f = mean + std * rng.normal(size=40) * 2.0
        got = D.standardised_mlp_logits(f, mean, 1.0 / std, wts, bs, bufs)
        with torch.no_grad():
            want = net(torch.from_numpy(((f - mean) / std).astype(np.float32))).numpy()
        np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)
        assert got.argmax() == want.argmax()
        assert bufs[1].min() >= 0.0 and (bufs[1] == 0.0).any()  # the hidden ReLU, some inputs skipped


def test_hysteresis_keeps_the_previous_level_unless_another_wins_by_more_than_h():
    q = np.array([0.0, 2.0, 2.4, -1.0], dtype=np.float32)
    assert D.hysteresis_choice(q, 1, 0.0) == 2  # h = 0: the argmax
    assert D.hysteresis_choice(q, 1, 0.5) == 1  # 2.4 - 2.0 <= 0.5: kept
    assert D.hysteresis_choice(q, 1, 0.3) == 2  # wins by 0.4 > 0.3
    assert D.hysteresis_choice(q, 0, 2.0) == 2  # 2.4 above the previous: switched
    assert D.hysteresis_choice(q, 0, 2.5) == 0  # within 2.5: kept
    assert D.hysteresis_choice(q, 3, 3.5) == 3  # 3.4 above the previous, within 3.5: kept
    assert D.hysteresis_choice(q, 3, 3.3) == 2
    assert D.hysteresis_choice(np.array([1.0, 1.0, 0.0]), 1, 0.0) == 0  # h = 0 with a tie: the plain argmax
    assert D.hysteresis_choice(q, 2, 5.0) == 2  # the previous is the argmax
    assert D.hysteresis_choice(q, -1, 5.0) == 2  # no previous level: the argmax


def test_the_shipped_controller_runs_an_episode_with_valid_commands():
    from exo_harness import registry as R
    from exo_harness.harness import RunSpec, run_one
    from exo_harness.knee_exo import SCENARIOS

    entry = R.entry("knee-exo", "dagger")
    assert entry is not None and entry.family == "learned" and entry.provenance["policy_dir"]
    c = D.DaggerController()
    assert c.required_preview_steps >= 1 and c.required_env_options == {"preview_torque": True}
    rec = run_one(RunSpec("dagger", SCENARIOS["nominal"], 7, gait="sm2019_2014007_c4", keep_trace=True))
    m = rec.record["metrics"]
    assert not rec.record["terminated_by"]
    assert np.isfinite(m["e_pos_rms_deg"]) and m["e_pos_rms_deg"] < 5.0
    commands = np.stack([rec.trace[f"valve_command_{i}"] for i in range(4)], axis=1)
    assert np.all(np.isfinite(commands)) and set(np.unique(commands)) <= {0.0, 1.0}


def test_a_tiny_training_run_writes_its_files_and_a_policy_that_decides(tmp_path):
    pytest.importorskip("torch")
    from exo_harness import protocol as P
    from tools.dagger.config import from_mapping
    from tools.dagger.train import train

    cfg = from_mapping(
        {
            "walker_names": ["sm2019_2014007_c4"],
            "scenarios": {"nominal": 1},
            "round0": {"episodes": 1},
            "dagger": {"rounds": 1, "episodes": 1},
            "policy": {"net_arch": [16]},
            "training": {"epochs": 2, "batch_size": 64},
            "validation": {"walker_names": ["sm2019_2014031_c4"], "seeds": [100], "hysteresis": [0.0, 1.0]},
        }
    )
    out = train(cfg, tmp_path / "run", progress=False, command="python -m tools.dagger.train --config c.yaml --out d")
    for name in (
        "policy_weights.npz",
        "normalization.json",
        "policy.json",
        "provenance.json",
        "config.yaml",
        "command.txt",
        "curves.csv",
        "curves.png",
        "validation.csv",
        "choice.json",
        "rounds/round_00/round.json",
        "rounds/round_01/trainer.pt",
    ):
        assert (out / name).is_file(), name
    curves = (out / "curves.csv").read_text().splitlines()
    assert curves[0].startswith("round,samples,train_loss,agreement") and len(curves) == 3
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["tuned_on"]["gaits"] == ["sm2019_2014007_c4"]
    assert prov["selected_on"]["gaits"] == ["sm2019_2014031_c4"]
    assert P.set_violations(prov) == []
    meta = json.loads((out / "policy.json").read_text())
    assert meta["hysteresis_logits"] in (0.0, 1.0) and meta["net_arch"] == [16]
    c = D.DaggerController(out)
    assert c.hysteresis == meta["hysteresis_logits"]
    # a policy without the nominal estimate decides in the one compiled call (the estimator's
    # arrays unread stand-ins) as it does step by step
    from exo_env.env import KneeExoEnv

    stepwise = D.DaggerController(out)
    stepwise._one_call = False
    env = KneeExoEnv(gait="sm2019_2014031_c4", preview_steps=c.required_preview_steps, **c.required_env_options)
    obs, _ = env.reset(seed=1)
    c.reset(1, env.describe())
    stepwise.reset(1, env.describe())
    assert c.nominal is None and c._one_call
    for _ in range(30):
        level = c.decide(obs)
        assert level == stepwise.decide(obs)
        obs, *_ = env.step(env.describe().force_levels.commands[level])
    with pytest.raises(FileExistsError):
        train(cfg, out, progress=False)


def test_the_expert_state_experiment_trains_and_runs_with_its_expert_beside_it(tmp_path):
    """policy.expert_state: mpc-long's estimate (ê [°], ê̇, d̂) as three more features, recorded
    with the round's data (a resumed round rebuilds the same features), and the experiment's
    controller running a round's policy with an mpc-long beside it in the harness."""
    pytest.importorskip("torch")
    from exo_harness.harness import RunSpec, run_one
    from exo_harness.knee_exo import SCENARIOS
    from tools.dagger.collect import features_of
    from tools.dagger.config import from_mapping
    from tools.dagger.expert_state import EXPERT_STATE_NAMES
    from tools.dagger.train import _load_round_data, train
    from tools.dagger.validate import EXPERT_STATE_CONTROLLER

    cfg = from_mapping(
        {
            "walker_names": ["sm2019_2014007_c4"],
            "scenarios": {"large-noise": 1},
            "round0": {"episodes": 1},
            "dagger": {"rounds": 1, "episodes": 1},
            "policy": {"net_arch": [16], "expert_state": True},
            "training": {"epochs": 1, "batch_size": 64},
            "validation": {
                "walker_names": ["sm2019_2014031_c4"],
                "scenarios": ["large-noise"],
                "seeds": [100],
                "hysteresis": [0.0],
            },
        }
    )
    out = train(cfg, tmp_path / "run", progress=False, command="python -m tools.dagger.train --config c.yaml --out d")
    stats = json.loads((out / "normalization.json").read_text())
    assert stats["feature_names"][-3:] == list(EXPERT_STATE_NAMES)
    assert json.loads((out / "policy.json").read_text())["expert_state"] is True
    data = _load_round_data(out / "rounds" / "round_00" / "data.npz")
    assert data.estimates.shape == (len(data), 3) and np.all(np.isfinite(data.estimates))
    # the estimate differs from the measured error under large noise: it is not the measurement again
    builder = D.FeatureBuilder(
        data_names := tuple(json.loads((out / "policy.json").read_text())["observation_names"]),
        np.asarray(json.loads((out / "policy.json").read_text())["force_level_commands"]),
        2,
        cfg.memory_lags,
    )
    rebuilt = features_of(data, builder)
    assert rebuilt.shape[1] == builder.n_features + 3
    np.testing.assert_array_equal(rebuilt[:, -3:], data.estimates.astype(np.float32))
    i_ang, i_ref = data_names.index("shank_angle"), data_names.index("shank_angle_ref")
    measured_deg = np.degrees(data.obs[:, i_ang] - data.obs[:, i_ref])
    assert np.sqrt(np.mean((measured_deg - data.estimates[:, 0]) ** 2)) > 0.5
    spec = RunSpec(
        EXPERT_STATE_CONTROLLER,
        SCENARIOS["large-noise"],
        100,
        gait="sm2019_2014031_c4",
        controller_params={"policy_dir": str(out)},
        keep_trace=False,
        warmup_acts=0,
    )
    rec = run_one(spec).record
    assert np.isfinite(rec["metrics"]["e_pos_rms_deg"])  # a policy of one epoch: it may lose the shank


def test_a_policy_with_its_own_nominal_estimate_trains_and_decides_with_it(tmp_path):
    """policy.nominal_estimate: the controller runs a NominalEstimator itself, and its last three
    inputs are that estimator's (ê [°], ê̇, d̂) on the same observations, as in training."""
    pytest.importorskip("torch")
    from exo_env.env import KneeExoEnv
    from exo_env.plant.nominal_estimator import NominalEstimator
    from exo_harness.knee_exo import SCENARIOS
    from tools.dagger.config import from_mapping
    from tools.dagger.train import _load_round_data, train

    cfg = from_mapping(
        {
            "walker_names": ["sm2019_2014007_c4"],
            "scenarios": {"large-noise": 1},
            "round0": {"episodes": 1},
            "dagger": {"rounds": 1, "episodes": 1},
            "policy": {"net_arch": [16], "nominal_estimate": True},
            "training": {"epochs": 1, "batch_size": 64},
            "validation": {
                "walker_names": ["sm2019_2014031_c4"],
                "scenarios": ["large-noise"],
                "seeds": [100],
                "hysteresis": [0.0],
            },
        }
    )
    out = train(cfg, tmp_path / "run", progress=False, command="python -m tools.dagger.train --config c.yaml --out d")
    assert json.loads((out / "policy.json").read_text())["nominal_estimator"] == {}
    assert json.loads((out / "normalization.json").read_text())["feature_names"][-3:] == list(D.NOMINAL_ESTIMATE_NAMES)
    assert _load_round_data(out / "rounds" / "round_00" / "data.npz").estimates.shape[1] == 3
    c = D.DaggerController(out)
    env = KneeExoEnv(
        gait="sm2019_2014031_c4", preview_steps=10, preview_torque=True, **SCENARIOS["large-noise"].env_kwargs()
    )
    obs, _ = env.reset(seed=3)
    c.reset(3, env.describe())
    ref = NominalEstimator()
    ref.reset(env.describe())
    for _ in range(20):
        f = c.features(obs)
        e, de, d = ref.update(obs)
        np.testing.assert_allclose(f[-3:], [np.degrees(e), de, d], rtol=0, atol=1e-12)
        obs, *_ = env.step(env.describe().force_levels.commands[5])  # any level: the valves are observed
    # the fused decision (features, estimate, network, choice in one compiled call) decides as
    # the step-by-step path does
    fused, stepwise = D.DaggerController(out, hysteresis=0.5), D.DaggerController(out, hysteresis=0.5)
    obs, _ = env.reset(seed=4)
    fused.reset(4, env.describe())
    stepwise.reset(4, env.describe())
    for _ in range(40):
        level = fused.decide(obs)
        f = stepwise.features(obs)
        q = D.standardised_mlp_logits(f, stepwise._mean, stepwise._inv_std, stepwise._wts, stepwise._bs, stepwise._bufs)
        assert level == D.hysteresis_choice(q, stepwise.builder.previous_level, 0.5)
        np.testing.assert_allclose(fused.last_logits, q, rtol=1e-6, atol=1e-6)
        obs, *_ = env.step(env.describe().force_levels.commands[level])
    with pytest.raises(ValueError, match="nominal_estimator"):
        meta = json.loads((out / "policy.json").read_text())
        (out / "policy.json").write_text(json.dumps({**meta, "nominal_estimator": {"estimator": "kalman"}}))
        D.DaggerController(out)


def test_the_configuration_keeps_to_the_protocols_walkers_and_seeds():
    from tools.dagger.config import from_mapping

    with pytest.raises(ValueError, match="below 1000"):
        from_mapping({"validation": {"seeds": [1000]}})
    with pytest.raises(ValueError, match="below 1000"):
        from_mapping({"env_seed_base": 900})  # 9 rounds × 72 environments would reach the evaluation seeds
    with pytest.raises(ValueError, match="never the test walkers"):
        from_mapping({"validation": {"walkers": "test"}})
    with pytest.raises(ValueError, match="train walkers only"):
        from_mapping({"walkers": "validation"})
    with pytest.raises(ValueError, match="unknown key"):
        from_mapping({"training": {"epoch": 3}})


def test_the_controller_refuses_an_environment_it_was_not_trained_for():
    from exo_env.env import KneeExoEnv

    c = D.DaggerController()
    env = KneeExoEnv(preview_steps=c.required_preview_steps)  # no torque preview: other observation names
    with pytest.raises(ValueError, match="observation_names differ"):
        c.reset(0, env.describe())
    with pytest.raises(ValueError, match="hysteresis"):
        D.DaggerController(hysteresis=-1.0)


def _dwells(levels: np.ndarray) -> list[int]:
    """The lengths [periods] of the runs of equal levels between two switches."""
    switches = np.flatnonzero(levels[1:] != levels[:-1]) + 1
    return np.diff(switches).tolist()


def test_the_dwell_restraint_holds_a_new_level_and_leaves_older_ones_to_the_hysteresis():
    """With D = 2 and an unreachable h_D no level the controller switches to is left before it
    has been applied for three periods (counted on the valve commands the environment applied),
    while the plain policy does leave levels after one or two on the same episode; D = 0 (the
    default) decides as the plain argmax at every step."""
    from exo_env.env import KneeExoEnv

    env = KneeExoEnv(gait="sm2019_2014031_c4", noise="large", preview_steps=10, preview_torque=True)
    d = env.describe()

    def applied_levels(controller) -> np.ndarray:
        obs, _ = env.reset(seed=5)
        controller.reset(5, d)
        levels = []
        while True:
            level = controller.decide(obs)
            levels.append(level)
            obs, _, term, trunc, _ = env.step(d.force_levels.commands[level])
            if term or trunc:
                return np.array(levels)

    plain = applied_levels(D.DaggerController(hysteresis=0.0))
    assert min(_dwells(plain)) <= 2
    held = applied_levels(D.DaggerController(hysteresis=0.0, dwell_periods=2, dwell_hysteresis=1e9))
    assert len(_dwells(held)) > 3 and min(_dwells(held)) >= 3
    np.testing.assert_array_equal(applied_levels(D.DaggerController(hysteresis=0.0, dwell_periods=0)), plain)
    assert D.restraint_threshold(0.5, 1, 2, 3.0) == 3.0 and D.restraint_threshold(0.5, 3, 2, 3.0) == 0.5
    assert D.restraint_threshold(2.0, 1, 2, 1.0) == 2.0  # the larger of the two
    for bad in ({"dwell_periods": -1}, {"dwell_periods": 1.5}, {"dwell_hysteresis": float("nan")}):
        with pytest.raises(ValueError, match="dwell"):
            D.DaggerController(**bad)


def test_the_low_passes_equal_the_hand_computed_recursion_and_restart_per_episode():
    obs, _ = _observations(12, seed=5)
    taus = (2.0, 7.5)
    b = D.FeatureBuilder(NAMES, COMMANDS, 2, lags=(1, 3), filters=taus)
    plain = D.FeatureBuilder(NAMES, COMMANDS, 2, lags=(1, 3))
    assert b.names == D.feature_names(NAMES, 16, (1, 3), taus)
    assert [n for n in b.names if n.startswith("lp")] == [f"lp{t:g}:{s}" for t in taus for s in D.SIGNALS]
    assert [n for n in b.names if not n.startswith("lp")] == plain.names  # nothing else moves
    for _episode in range(2):  # a second episode restarts the low-passes
        b.reset(None), plain.reset(None)
        m = None
        for k in range(len(obs)):
            s = b.signals(obs[k])
            f = dict(zip(b.names, b.features(obs[k])))
            g = dict(zip(plain.names, plain.features(obs[k])))
            assert all(f[n] == g[n] for n in plain.names)
            m = np.tile(s, (len(taus), 1)) if m is None else m  # started at the episode's first value
            for i, tau in enumerate(taus):
                a = 1.0 - np.exp(-1.0 / tau)
                m[i] = m[i] + a * (s - m[i])
                for j, stem in enumerate(D.SIGNALS):
                    assert f[f"lp{tau:g}:{stem}"] == pytest.approx(m[i, j], rel=1e-12, abs=1e-12)
        assert not np.allclose(m[1], b.signals(obs[-1]))  # a real average, not the last value
    with pytest.raises(ValueError, match="time constants"):
        D.FeatureBuilder(NAMES, COMMANDS, 2, filters=(0.0,))


def test_the_actuator_signal_is_the_applied_levels_force_times_the_observed_ratio_with_its_memory():
    names = (*NAMES, "transmission_ratio")
    obs, levels = _observations(10, names=names, seed=8)
    forces = np.linspace(-3000.0, 4500.0, 16)  # [N], one per level, made up
    lags, taus = (1, 2, 4), (3.0,)
    b = D.FeatureBuilder(names, COMMANDS, 2, lags=lags, filters=taus, level_forces_n=forces)
    plain = D.FeatureBuilder(names, COMMANDS, 2, lags=lags, filters=taus)
    assert b.names == D.feature_names(names, 16, lags, taus, actuator_signal=True)
    assert set(plain.names) < set(b.names)
    extra = [n for n in b.names if n not in plain.names]
    assert extra == [D.ACTUATOR_SIGNAL, *(f"d{j}:{D.ACTUATOR_SIGNAL}" for j in lags), f"lp3:{D.ACTUATOR_SIGNAL}"]
    b.reset(None), plain.reset(None)
    ratio = obs[:, names.index("transmission_ratio")].astype(np.float64)
    tau_a = forces[levels] * ratio  # F_level · dz1/dψ [N·m], by hand
    m = tau_a[0]
    for k in range(len(obs)):
        f = dict(zip(b.names, b.features(obs[k])))
        g = dict(zip(plain.names, plain.features(obs[k])))
        assert all(f[n] == g[n] for n in plain.names)  # the five signals' features do not move
        assert f[D.ACTUATOR_SIGNAL] == pytest.approx(tau_a[k], rel=1e-12)
        for j in lags:
            assert f[f"d{j}:{D.ACTUATOR_SIGNAL}"] == pytest.approx(tau_a[k] - tau_a[max(k - j, 0)], rel=1e-12, abs=1e-9)
        m = m + (1.0 - np.exp(-1.0 / 3.0)) * (tau_a[k] - m)
        assert f[f"lp3:{D.ACTUATOR_SIGNAL}"] == pytest.approx(m, rel=1e-12)
        assert b.signals(obs[k])[5] == pytest.approx(tau_a[k], rel=1e-12)
    with pytest.raises(ValueError, match="transmission_ratio"):
        D.FeatureBuilder(NAMES, COMMANDS, 2, level_forces_n=forces)
    with pytest.raises(ValueError, match="one finite force"):
        D.FeatureBuilder(names, COMMANDS, 2, level_forces_n=forces[:5])


def test_the_controller_rebuilds_the_low_passes_that_policy_json_names(tmp_path):
    from exo_env.env import KneeExoEnv
    from tools.dagger.train import write_policy

    env = KneeExoEnv(preview_steps=2, preview_torque=True)
    d = env.describe()
    b = D.FeatureBuilder(d.observation_names, d.force_levels.commands, d.n_rails, (1, 2), (4.0,))
    rng = np.random.default_rng(0)
    layers = [
        (rng.normal(size=(8, b.n_features)).astype(np.float32), np.zeros(8, np.float32)),
        (rng.normal(size=(b.n_levels, 8)).astype(np.float32), np.zeros(b.n_levels, np.float32)),
    ]
    stats = {"feature_names": b.names, "mean": [0.0] * b.n_features, "std": [1.0] * b.n_features}
    meta = {
        "observation_names": list(d.observation_names),
        "env_kwargs": {"preview_steps": 2, "preview_torque": True},
        "n_rails": d.n_rails,
        "force_level_commands": d.force_levels.commands.tolist(),
        "memory_lags": [1, 2],
        "filter_time_constants": [4.0],
        "net_arch": [8],
    }
    write_policy(tmp_path, layers, stats, meta)
    c = D.DaggerController(tmp_path)
    assert c.builder.filters == (4.0,) and c.builder.names == b.names
    obs, _ = env.reset(seed=1)
    c.reset(1, d)
    b.reset(d.noise)
    for _ in range(5):
        want = int(np.argmax(D.relu_mlp_logits(layers, b.features(obs))))
        assert c.decide(obs) == want
        obs, *_ = env.step(d.force_levels.commands[want])
    # a policy.json without the key (the format before the low-passes) has none
    b0 = D.FeatureBuilder(d.observation_names, d.force_levels.commands, d.n_rails, (1, 2))
    layers[0] = (layers[0][0][:, : b0.n_features].copy(), layers[0][1])
    stats0 = {"feature_names": b0.names, "mean": [0.0] * b0.n_features, "std": [1.0] * b0.n_features}
    meta.pop("filter_time_constants")
    write_policy(tmp_path / "old", layers, stats0, meta)
    assert D.DaggerController(tmp_path / "old").builder.names == b0.names
    # with the actuator signal, policy.json carries the levels' forces it was trained with
    ba = D.FeatureBuilder(
        d.observation_names, d.force_levels.commands, d.n_rails, (1, 2), (4.0,), d.force_levels.forces_n
    )
    layers[0] = (rng.normal(size=(8, ba.n_features)).astype(np.float32), layers[0][1])
    stats_a = {"feature_names": ba.names, "mean": [0.0] * ba.n_features, "std": [1.0] * ba.n_features}
    meta_a = {**meta, "filter_time_constants": [4.0], "actuator_level_forces_n": d.force_levels.forces_n.tolist()}
    write_policy(tmp_path / "actuator", layers, stats_a, meta_a)
    ca = D.DaggerController(tmp_path / "actuator")
    assert ca.builder.names == ba.names and ca.builder.actuator_signal
    obs, _ = env.reset(seed=2)
    ca.reset(2, d)
    ba.reset(d.noise)
    for _ in range(5):
        want = int(np.argmax(D.relu_mlp_logits(layers, ba.features(obs))))
        assert ca.decide(obs) == want
        obs, *_ = env.step(d.force_levels.commands[want])
    # the shipped policy's features are those policy.json describes
    shipped = D.DaggerController()
    assert shipped.builder.filters == tuple(shipped.meta.get("filter_time_constants", ()))


def test_the_switch_term_charges_only_mass_off_a_level_the_expert_kept():
    torch = pytest.importorskip("torch")
    from tools.dagger import net as N

    big = 60.0
    logits = torch.full((3, 4), -big)
    logits[0, 2] = big  # all mass on the previous level 2, which the expert kept
    logits[1, 1] = big  # all mass on level 1, the previous level 3 kept by the expert
    logits[2, 0] = big  # the expert changed the level (0 -> 1): never charged
    previous = torch.tensor([2, 3, 0])
    labels = torch.tensor([2, 3, 1])
    terms = [float(N.switch_term(logits[i : i + 1], previous[i : i + 1], labels[i : i + 1])) for i in range(3)]
    assert terms == pytest.approx([0.0, 1.0, 0.0], abs=1e-6)
    assert float(N.switch_term(logits, previous, labels)) == pytest.approx(1.0 / 3.0, abs=1e-6)
    uniform = torch.zeros((1, 4))
    assert float(N.switch_term(uniform, torch.tensor([1]), torch.tensor([1]))) == pytest.approx(0.75)
    assert float(N.switch_term(uniform, torch.tensor([-1]), torch.tensor([-1]))) == 0.0  # no previous level
    # weighted: sample 1's charge of 1.0 counts five times, the others none anyway
    weights = torch.tensor([1.0, 5.0, 1.0])
    assert float(N.switch_term(logits, previous, labels, weights)) == pytest.approx(5.0 / 3.0, abs=1e-5)
    # in training the loss is the cross-entropy plus λ times the term (weights held fixed: lr 0)
    net = N.build(3, (8,), 4, seed=0)
    opt = torch.optim.SGD(net.parameters(), lr=0.0)
    x = np.random.default_rng(0).normal(size=(256, 3)).astype(np.float32)
    y = np.random.default_rng(1).integers(0, 4, 256)
    prev = np.where(np.arange(256) % 2 == 0, y, (y + 1) % 4)  # the expert kept every second sample's level
    with pytest.raises(ValueError, match="previous applied level"):
        N.fit(net, opt, x, y, 1, 64, torch.Generator().manual_seed(0), switch_penalty=1.0)
    ce = N.fit(net, opt, x, y, 1, 256, torch.Generator().manual_seed(0))
    both = N.fit(net, opt, x, y, 1, 256, torch.Generator().manual_seed(0), previous=prev, switch_penalty=2.0)
    with torch.no_grad():
        term = float(N.switch_term(net(torch.from_numpy(x)), torch.from_numpy(prev), torch.from_numpy(y)))
    assert 0.1 < term < 0.5
    assert both == pytest.approx(ce + 2.0 * term, rel=1e-5)


def test_the_rule_scores_penalise_switches_and_energy_beyond_the_allowances():
    from tools.dagger.config import from_mapping
    from tools.dagger.validate import candidate_row, choose, rule_score

    cfg = from_mapping(
        {"validation": {"switch_penalty": 0.02, "switch_allowance": 2, "energy_penalty": 0.01, "energy_allowance": 2}}
    )
    ref = {"nominal": {"e_pos_rms_deg": 0.4, "n_force_switches": 16.0, "energy_in_j": 9.0, "terminated": 0}}

    def row(round_, e, sw, en):
        m = {"nominal": {"e_pos_rms_deg": e, "n_force_switches": sw, "energy_in_j": en, "terminated": 0}}
        m["nominal"].update(e_vel_rms_rad_s=0.0, max_abs_pos_err_deg=0.0)
        r = candidate_row(round_, 0.0, m, ref)
        r["rule_score"] = rule_score(r, cfg)
        return r

    a, b, c = row(0, 0.38, 24.0, 15.0), row(1, 0.40, 18.0, 11.0), row(2, 0.40, 17.0, 10.0)
    assert a["d_switches"] == pytest.approx(8.0) and a["d_energy_j"] == pytest.approx(6.0)
    assert a["rule_score"] == pytest.approx(0.95 + 0.02 * 6 + 0.01 * 4)
    assert b["rule_score"] == pytest.approx(1.0) and c["rule_score"] == pytest.approx(1.0)  # within the allowances
    assert choose([a, b, c], 0.01)["round"] == 2  # b and c tie: the fewer switches
    assert choose([a, b], 0.01)["round"] == 1
    for r in (a, b):  # without the penalties: the plain score
        r.pop("rule_score")
    assert choose([a, b], 0.01)["round"] == 0
    with pytest.raises(ValueError, match="switch_penalty"):
        from_mapping({"training": {"switch_penalty": -1.0}})


def test_a_valve_command_that_is_no_force_level_is_named_and_leaves_the_memory_as_it_was():
    obs, _ = _observations(3)
    b = D.FeatureBuilder(NAMES, COMMANDS, 2, lags=(1, 2))
    b.reset(None)
    b.features(obs[0])
    hist = b._hist.copy()
    for bad_valves in ([-1, 0, 1, 0], [2, 0, 0, 0], [0.0, 0.0, 1.6, 0.0]):
        bad = obs[1].copy()
        bad[[NAMES.index(v) for v in ("valve_a", "valve_b", "valve_c", "valve_d")]] = bad_valves
        with pytest.raises(ValueError, match="no force level"):
            b.features(bad)
        np.testing.assert_array_equal(b._hist, hist)  # refused before the memory moved on
    f1 = dict(zip(b.names, b.features(obs[1])))
    want = obs[1].astype(np.float64)[NAMES.index("knee_rate")] - obs[0].astype(np.float64)[NAMES.index("knee_rate")]
    assert f1["d1:knee_rate"] == pytest.approx(want)


def test_the_compiled_gru_step_equals_torchs_gru_over_an_episode():
    """agents.tracking_estimator.gru_step against torch.nn.GRU (an independent implementation of
    the same equations) on made-up weights and a 60-step input sequence, the head included."""
    torch = pytest.importorskip("torch")
    from agents.tracking_estimator import GruEstimator

    torch.manual_seed(3)
    n_in, hidden = 7, 5
    gru, head = torch.nn.GRU(n_in, hidden, batch_first=True), torch.nn.Linear(hidden, 2)
    rng = np.random.default_rng(4)
    mean, inv_std = rng.normal(size=n_in), rng.uniform(0.5, 2.0, n_in)
    est = GruEstimator(
        {
            "weight_ih": gru.weight_ih_l0.detach().numpy(),
            "weight_hh": gru.weight_hh_l0.detach().numpy(),
            "bias_ih": gru.bias_ih_l0.detach().numpy(),
            "bias_hh": gru.bias_hh_l0.detach().numpy(),
            "head_weight": head.weight.detach().numpy(),
            "head_bias": head.bias.detach().numpy(),
            "input_mean": mean,
            "input_inv_std": inv_std,
        }
    )
    u = rng.normal(size=(60, n_in)) * 3.0
    x = torch.tensor(((u - mean) * inv_std)[None], dtype=torch.float32)
    with torch.no_grad():
        want = head(gru(x)[0])[0].numpy()
    for _episode in range(2):  # reset: the second episode starts again from h = 0
        est.reset()
        got = np.array([est.step(u[k]) for k in range(len(u))])
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-5)
    with pytest.raises(ValueError, match="weight_hh has shape"):
        GruEstimator({**est.arrays, "weight_hh": np.zeros((3, 3), np.float32)})


def test_a_tiny_run_with_the_estimator_fits_it_on_true_errors_and_ships_it_with_the_policy(tmp_path):
    pytest.importorskip("torch")
    from agents.tracking_estimator import ESTIMATOR_FILE, GruEstimator
    from tools.dagger.config import from_mapping
    from tools.dagger.train import train

    cfg = from_mapping(
        {
            "walker_names": ["sm2019_2014007_c4"],
            "scenarios": {"large-noise": 1},
            "round0": {"episodes": 4},
            "dagger": {"rounds": 1, "episodes": 1},
            "policy": {"net_arch": [16], "memory_lags": [1, 2], "actuator_signal": True},
            "estimator": {"hidden": 4, "epochs": 2, "batch_episodes": 2},
            "training": {"epochs": 1, "batch_size": 64},
            "validation": {"walker_names": ["sm2019_2014031_c4"], "scenarios": ["large-noise"], "seeds": [100]},
        }
    )
    out = train(cfg, tmp_path / "run", progress=False, command="python -m tools.dagger.train --config c.yaml --out d")
    record = json.loads((out / "estimator.json").read_text())
    assert record["hidden"] == 4 and record["episodes_fit"] == 3 and record["episodes_held_out"] == 1
    assert np.isfinite(record["held_out_rms_e_deg"]) and record["held_out_rms_e_deg"] > 0
    meta = json.loads((out / "policy.json").read_text())
    assert meta["estimator"]["hidden"] == 4
    c = D.DaggerController(out)
    assert c.builder.estimator is not None and c.builder.names[-6:] == ["est:e", "est:de"] + [
        f"est_h:{k}" for k in range(4)
    ]
    np.testing.assert_array_equal(
        GruEstimator.load(out / ESTIMATOR_FILE).arrays["weight_ih"], c.builder.estimator.arrays["weight_ih"]
    )
    # the features at run time hold the estimator's output for the observations so far
    from exo_env.env import KneeExoEnv

    env = KneeExoEnv(gait="sm2019_2014031_c4", noise="large", preview_steps=10, preview_torque=True)
    obs, _ = env.reset(seed=5)
    d = env.describe()
    c.reset(5, d)
    twin = GruEstimator(c.builder.estimator.arrays)
    for _ in range(4):
        f = c.builder.features(obs)
        u = np.concatenate([f[: c.builder.estimator_inputs - 3], [d.noise.angle_std_rad, d.noise.rate_std_rad_s, 0.0]])
        np.testing.assert_allclose(f[-6:-4], twin.step(u), rtol=1e-6)
        obs, *_ = env.step(d.force_levels.commands[0])


@pytest.mark.parametrize("h,dwell", [(0.0, (0, 0.0)), (1.0, (0, 0.0)), (0.0, (2, 1.5))])
def test_the_one_call_decision_equals_the_step_by_step_one(h, dwell):
    """DaggerController.decide's compiled decision (features, network and choice in one call)
    against the same controller deciding step by step (the builder, the network, then the
    argmax or :func:`hysteresis_choice`): the same level and the same logits at every step of an
    episode under large noise, a second episode after reset included."""
    from exo_env.env import KneeExoEnv

    fused, stepwise = (
        D.DaggerController(hysteresis=h, dwell_periods=dwell[0], dwell_hysteresis=dwell[1]) for _ in "ab"
    )
    stepwise._one_call = False
    assert fused._one_call
    env = KneeExoEnv(gait="sm2019_2014031_c4", noise="large", preview_steps=10, preview_torque=True)
    d = env.describe()
    for seed in (3, 4):
        obs, _ = env.reset(seed=seed)
        fused.reset(seed, d)
        stepwise.reset(seed, d)
        n = 0
        while True:
            level = fused.decide(obs)
            assert level == stepwise.decide(obs)
            np.testing.assert_array_equal(fused.last_logits, stepwise.last_logits)
            assert fused.builder.previous_level == stepwise.builder.previous_level
            obs, _, term, trunc, _ = env.step(d.force_levels.commands[level])
            n += 1
            if term or trunc:
                break
        assert n > 100
    with pytest.raises(ValueError, match="no force level"):
        bad = obs.copy()
        bad[list(d.observation_names).index("valve_a")] = 7.0
        fused.decide(bad)


def test_just_switched_reads_the_two_previous_levels_one_hots():
    from tools.dagger.train import just_switched, previous_levels

    b = D.DaggerController().builder
    raw = np.zeros((3, b.n_features))
    i1, i2 = b.names.index("level_prev1:0"), b.names.index("level_prev2:0")
    for row, (p1, p2) in enumerate([(3, 3), (2, 3), (0, 5)]):
        raw[row, i1 + p1] = raw[row, i2 + p2] = 1.0
    assert just_switched(raw, b).tolist() == [False, True, True]
    assert previous_levels(raw, b).tolist() == [3, 2, 0]
