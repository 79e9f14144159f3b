"""The fast fixed-step integrator against the stiff reference solver (``reference.py``: the model's
equations implemented a second time, sharing no physics function with the kernel), and the
energy balance."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from baselines.nearest_level import NearestLevelController
from exo_env.env import KneeExoEnv
from exo_env.plant import kernel as K
from exo_env.plant import reference as R
from exo_env.plant.hydraulics import stored_energy_density
from exo_env.plant.plant import Plant
from exo_env.plant.reference import simulate_reference

FINE = dict(mech_step_s=1e-4, chamber_step_s=1e-5, valve_step_s=1e-5, settle_step_s=1e-5)


def recorded_cycle(grf: str, seed: int = 0, jitter: int = 0) -> tuple[KneeExoEnv, np.ndarray, np.ndarray]:
    """One gait cycle under a feed-forward + PD controller; returns the env, the initial state
    and the valve-command sequence. ``jitter`` > 0 adds random level offsets (more switching)."""
    env = KneeExoEnv(grf=grf, noise="none")
    ctrl = NearestLevelController()
    obs, _ = env.reset(seed=seed)
    ctrl.reset(seed, env.describe())
    rng = np.random.default_rng(seed)
    levels = env.plant.levels
    S0 = env.unwrapped._S.copy()
    commands = []
    while True:
        cmd = ctrl.act(obs)
        if jitter:
            k = levels.index_of(cmd) + int(rng.integers(-jitter, jitter + 1))
            cmd = levels.commands[min(max(k, 0), levels.n_levels - 1)]
        commands.append(cmd)
        obs, _, terminated, truncated, _ = env.step(cmd)
        assert not terminated
        if truncated:
            return env, S0, np.array(commands)


def replay(plant: Plant, S0: np.ndarray, commands: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shank angle after every period and the final state, with the fast kernel."""
    S = S0.copy()
    hist = np.tile(np.argmax(S0[K.S_Y :].reshape(4, -1), axis=1), (plant.n_hist, 1))
    out = np.zeros(K.O_SIZE)
    angle = []
    for cmd in commands:
        plant.step(S, hist, cmd, out)
        angle.append(S[K.S_PHI2])
    return np.array(angle), S


def with_integrator(plant: Plant, settings: dict | None) -> Plant:
    return Plant(
        plant.gait, plant.hydraulics, plant.transmission, plant.leg, plant.contact, plant.grf, plant.dt, settings
    )


@pytest.fixture(scope="module")
def reference_run() -> tuple[KneeExoEnv, np.ndarray, np.ndarray, R.ReferenceResult]:
    """The stiff reference over the first quarter of a recorded gait cycle (its commands replayed).

    The implicit solver costs about 0.05 s per 10-ms period, a whole cycle about ten seconds. The
    first quarter is the loading response and mid-stance (the ground reaction acting throughout),
    with eight force levels and the largest difference from the kernel (the error peaks near
    0.06° in it: 0.03° RMS; over the first half, 0.04° RMS at the same peak, in 3 s more); the
    swing's integration is checked against ten times finer steps by the tests below."""
    env, S0, commands = recorded_cycle("data")
    commands = commands[: env.n_steps // 4]
    ref = simulate_reference(env.plant, S0, commands)
    return env, S0, commands, ref


def test_fast_integrator_matches_stiff_reference(reference_run) -> None:
    """A quarter of a gait cycle (stance) under a fixed valve-command sequence: ≤ 0.05° RMS, ≤ 2 %
    supply energy."""
    env, S0, commands, ref = reference_run
    assert len(commands) == env.n_steps // 4 and len(np.unique(commands, axis=0)) > 3
    # the window lies in stance: the recorded ground reaction acts on every step of it
    plant = env.plant
    assert all(plant.gait.sample(S0[K.S_T] + k * plant.dt)[0][K.G_FY] > 20.0 for k in range(len(commands) + 1))
    angle, S = replay(env.plant, S0, commands)
    rms_deg = np.degrees(np.sqrt(np.mean((angle - ref.shank_angle) ** 2)))
    energy_err = abs(S[K.S_E_IN] - ref.energy_in[-1]) / abs(ref.energy_in[-1])
    assert rms_deg <= 0.05, f"knee angle RMS difference {rms_deg:.4f}°"
    assert energy_err <= 0.02, f"supply energy difference {energy_err:.2%}"
    # and the scheme converges: ten times finer steps land much closer still
    angle_fine, S_fine = replay(with_integrator(env.plant, FINE), S0, commands)
    rms_fine = np.degrees(np.sqrt(np.mean((angle_fine - ref.shank_angle) ** 2)))
    assert rms_fine < 0.5 * rms_deg + 1e-3
    assert abs(S_fine[K.S_E_IN] - ref.energy_in[-1]) / abs(ref.energy_in[-1]) < 0.002


def test_contact_model_run_converges_with_step_size() -> None:
    """With the ground-contact model (which the reference solver cannot represent), the default
    steps agree with ten times finer ones."""
    env, S0, commands = recorded_cycle("model", seed=1)
    angle, S = replay(env.plant, S0, commands)
    angle_fine, S_fine = replay(with_integrator(env.plant, FINE), S0, commands)
    assert np.degrees(np.sqrt(np.mean((angle - angle_fine) ** 2))) <= 0.05
    assert abs(S[K.S_E_IN] - S_fine[K.S_E_IN]) <= 0.02 * abs(S_fine[K.S_E_IN])


def stored_energy(S: np.ndarray, plant: Plant) -> float:
    """Σ V_i ∫_{p_LP}^{p_i} p/β(p) dp, by quadrature of the bulk-modulus model."""
    z1 = K.transmission(np.pi + S[K.S_PHI2] - plant.gait.sample(S[K.S_T])[0][K.G_PHI3], plant.T)[0]
    volumes = plant.volumes(z1)
    return sum(v * stored_energy_density(p, plant.hydraulics) for v, p in zip(volumes, S[K.S_P : K.S_P + 4]))


@pytest.mark.parametrize("grf", ["data", "model"])
def test_energy_balance(grf: str) -> None:
    """Supply energy = Δ stored fluid energy + work on the knee + throttling + returned to the
    low-pressure rail, to within 1 % of the gross energy drawn from the high-pressure rail."""
    env, S0, commands = recorded_cycle(grf, seed=2, jitter=2)
    angle, S = replay(env.plant, S0, commands)
    drawn = S[K.S_E_GROSS]
    assert drawn > 10.0 and S[K.S_E_THROTTLE] > 0
    balance = (
        stored_energy(S, env.plant) - stored_energy(S0, env.plant) + S[K.S_W_MECH] + S[K.S_E_THROTTLE] + S[K.S_E_RETURN]
    )
    assert abs(S[K.S_E_IN] - balance) <= 0.01 * drawn, (S[K.S_E_IN], balance, drawn)
    # recuperation is real: the net supply energy is below the gross draw
    assert S[K.S_E_IN] < drawn


def reference_stored_energy(plant: Plant, t: float, phi2: float, pressures: np.ndarray) -> float:
    """Σ V_i ∫_{p_LP}^{p_i} p/β(p) dp with the reference solver's own volumes and β(p)."""
    hyd = R.Hydraulics(plant.hydraulics)
    trans = R.Transmission(plant.transmission, plant.hydraulics.stroke_ab_m)
    phi3 = R.gait_row(plant.gait.table, plant.gait.period_s, t)[K.G_PHI3]
    volumes, _ = hyd.volumes(trans(np.pi + phi2 - phi3)[0])
    density = [quad(lambda x: x / hyd.bulk_modulus(x), hyd.rails[0], p, limit=200)[0] for p in pressures]
    return float(np.dot(volumes, density))


def test_energy_balance_agrees_with_reference(reference_run) -> None:
    """The reference solver's own energy integrals close the same balance, with its own volumes
    and fluid model for the stored energy."""
    env, S0, commands, ref = reference_run
    stored_0 = reference_stored_energy(env.plant, S0[K.S_T], S0[K.S_PHI2], S0[K.S_P : K.S_P + 4])
    stored_end = reference_stored_energy(env.plant, ref.t[-1], ref.shank_angle[-1], ref.pressures[-1])
    balance = stored_end - stored_0 + ref.work_on_knee[-1] + ref.energy_throttle[-1] + ref.energy_returned[-1]
    assert abs(ref.energy_in[-1] - balance) <= 0.01 * ref.energy_drawn[-1]
