"""What a KneeExo-v0 observation is made of (docs/MODEL.md, "What a controller observes").

Every observation entry must be a function of what a real controller has: the measured signals
with their noise, the gait reference, the nominal model and its own past commands. These tests
perturb what a controller cannot measure and check that no entry moves:

* the true plant state and the plant's outputs, under a fixed measurement (the compiled
  observation assembly itself);
* the true leg parameters under a model mismatch (the reference knee torque comes from the
  nominal leg);

and that the entries derived from the shank angle carry the measured angle's noise.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from baselines.registry import make_controller
from exo_env import env_kernel as EK
from exo_env.env import KneeExoEnv
from exo_env.plant import kernel as K

# entries that are functions of the measured shank angle / rate (with their noise)
ANGLE_DERIVED = ("shank_angle", "knee_angle", "transmission_ratio")
RATE_DERIVED = ("shank_rate", "knee_rate")


def _assemble(env: KneeExoEnv, S: np.ndarray, out: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The compiled observation assembly of ``env``'s current step, on the given arrays."""
    obs = env._obs.copy()
    p = env.plant
    EK.fill_observation(
        S,
        p.gait.table,
        p.gait.period_s,
        env.dt,
        env._row.copy(),
        out,
        env._command.copy(),
        env._E.copy(),
        R,
        env._bounds[0],
        env._bounds[1],
        obs,
        np.zeros(K.G_SIZE),
        p.T,
    )
    return obs


@pytest.mark.parametrize("preview_torque", [False, True])
def test_no_observation_entry_reads_the_true_state_or_the_plant_outputs(preview_torque):
    env = KneeExoEnv(noise="large", preview_steps=3, preview_torque=preview_torque)
    env.reset(seed=3)
    for _ in range(37):  # into stance, where the ground reaction loads the knee
        env.step(env.action_space.sample())
    S, out, R = env._S.copy(), env._out.copy(), env._R.copy()
    base = _assemble(env, S, out, R)
    rng = np.random.default_rng(0)
    S2 = S * (1.0 + rng.uniform(-0.5, 0.5, S.shape)) + rng.normal(0.0, 1.0, S.shape)
    S2[K.S_T] = S[K.S_T]  # the time (the gait phase) is the one state a controller knows
    out2 = out * (1.0 + rng.uniform(-0.5, 0.5, out.shape)) + rng.normal(0.0, 1.0, out.shape)
    np.testing.assert_array_equal(_assemble(env, S2, out2, R), base)


def test_a_measurement_moves_exactly_the_entries_derived_from_it():
    env = KneeExoEnv(noise="small")
    controller = make_controller("pd-fsa2")
    obs, _ = env.reset(seed=1)
    controller.reset(1, env.describe())
    for _ in range(80):  # into swing: the knee flexed, where the transmission ratio varies
        obs, *_ = env.step(controller.act(obs))
    names = env.observation_names
    S, out, R = env._S.copy(), env._out.copy(), env._R.copy()
    base = _assemble(env, S, out, R)
    for field, expected in (
        (EK.R_ANGLE_MEAS, set(ANGLE_DERIVED)),
        (EK.R_RATE_MEAS, set(RATE_DERIVED)),
        (EK.R_EXT_MEAS, {"ext_torque"}),
    ):
        R2 = R.copy()
        R2[field] += 0.01
        moved = {n for n, a, b in zip(names, base, _assemble(env, S, out, R2)) if a != b}
        assert moved == expected, (field, moved)


def _tracked_run(noise: str, seed: int):
    """(observation, info) pairs of a run tracked by PD + FSA2 (the knee moves through its
    walking range, where the transmission ratio varies)."""
    env = KneeExoEnv(noise=noise)
    controller = make_controller("pd-fsa2")
    obs, info = env.reset(seed=seed)
    controller.reset(seed, env.describe())
    pairs = []
    for _ in range(env.n_steps):
        obs, _, term, trunc, info = env.step(controller.act(obs))
        pairs.append((obs, info))
        if term or trunc:
            break
    return env.observation_names, pairs


def _transmission_curve(*runs) -> tuple[np.ndarray, np.ndarray]:
    """(ψ, dz1/dψ) at the true knee angles of the given runs, from the plant's own outputs
    (``info``, computed from the true state), sorted by ψ: the plant's transmission curve."""
    infos = [info for pairs in runs for _, info in pairs]
    psi, first = np.unique([info["knee_angle"] for info in infos], return_index=True)
    ratio = np.array([infos[i]["transmission_ratio"] for i in first])
    return psi, ratio


def test_the_angle_derived_entries_carry_the_measured_angles_noise():
    """Under large noise the observed knee angle is π + φ2,meas − φ3 and the observed ratio is
    dz1/dψ at that angle: the plant's transmission curve (read from a noise-free run's info,
    the plant's own outputs) evaluated at the *measured* ψ, not the true one."""
    names, pairs = _tracked_run("large", 5)
    psi_curve, ratio_curve = _transmission_curve(_tracked_run("none", 0)[1], pairs)  # dense in ψ
    curve = CubicSpline(psi_curve, ratio_curve)
    ix = {n: names.index(n) for n in ("shank_angle", "knee_angle", "transmission_ratio")}
    assert np.ptp(ratio_curve) > 0.01  # the run spans the ratio's rise (m/rad)
    far_from_truth = checked = 0
    for obs, info in pairs:
        phi3 = obs[ix["shank_angle"]] + math.pi - obs[ix["knee_angle"]]
        true_phi3 = info["shank_angle"] + math.pi - info["knee_angle"]
        assert phi3 == pytest.approx(true_phi3, abs=1e-5)  # the thigh is prescribed: exact
        psi_meas = float(obs[ix["knee_angle"]])
        if not psi_curve[0] < psi_meas < psi_curve[-1]:
            continue
        expected = curve(psi_meas)  # the smooth curve through the plant's (ψ, dz1/dψ) samples
        off = abs(obs[ix["transmission_ratio"]] - info["transmission_ratio"])
        # the measured ψ's ratio (to the curve's interpolation error), not the true ψ's
        assert abs(obs[ix["transmission_ratio"]] - expected) < max(0.25 * off, 1e-4)
        far_from_truth += off > 5e-4
        checked += 1
    assert checked > len(pairs) // 2
    assert far_from_truth > checked // 8  # the noise shows: it is not the true ratio


def test_the_reference_under_model_mismatch_is_the_nominal_models():
    """Perturbed masses, friction and contact change the plant, never the observed reference:
    with the same commands, the reference entries (angle, rate, acceleration, the reference
    knee torque now and in the preview) equal those of the nominal environment step by step."""
    spreads = {"mass_spread": 0.3, "friction_spread": 0.3, "contact_stiffness_spread": 0.2}
    nominal = KneeExoEnv(noise="none", preview_steps=4, preview_torque=True)
    names = nominal.observation_names
    refs = [i for i, n in enumerate(names) if "_ref" in n]
    assert any(names[i].startswith("knee_torque_ref") for i in refs)
    # the commands of a tracked nominal run, replayed open loop on both plants
    _, pairs = _tracked_run("none", 0)
    commands = [info["valve_command"] for _, info in pairs[:60]]
    for seed in (11, 12, 13):
        perturbed = KneeExoEnv(noise="none", preview_steps=4, preview_torque=True, randomize=spreads)
        obs_p, _ = perturbed.reset(seed=seed)
        assert perturbed.plant.leg != nominal.plant.leg  # the plant did change
        obs_n, _ = nominal.reset(seed=seed)
        np.testing.assert_array_equal(obs_p[refs], obs_n[refs])
        np.testing.assert_array_equal(obs_p[names.index("valve_a") :], obs_n[names.index("valve_a") :])
        for command in commands:
            obs_p, *_ = perturbed.step(command)
            obs_n, *_ = nominal.step(command)
            np.testing.assert_array_equal(obs_p[refs], obs_n[refs])
        i = names.index("shank_angle")
        assert 1e-4 < abs(obs_p[i] - obs_n[i]) < 0.2  # the plants differ (and both still track)
