"""More than two pressure rails: the supply energy counts every rail above the tank, and a
force switch is a change of force (not of command).

References are hand calculations: the orifice law Q = Q_nom/√p_nom · √Δp with the datasheet
numbers, rail pressures equally spaced between 1 atm and 200 bar, and the force law
F = p_A A_A − p_B A_B + ½ p_C A_C − ½ p_D A_D in exact rational arithmetic.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest

from exo_env.env import KneeExoEnv
from exo_env.plant import kernel as K
from exo_env.plant.hydraulics import HydraulicParams, fluid_state

BAR = 1e5
P_TANK, P_HP = 1.01325 * BAR, 200.0 * BAR
P_MID = 0.5 * (P_TANK + P_HP)  # three rails, equally spaced
GAIN = 1.5e-3 / 60.0 / math.sqrt(35.0 * BAR)  # Q_nom = 1.5 L/min at p_nom = 35 bar [m³/(s·√Pa)]


def _chamber_energies(p_chamber: float, rail: int, duration_s: float = 1e-3, n: int = 4) -> dict[str, float]:
    """Integrate one chamber of a 3-rail actuator connected to ``rail`` (valves at rest) in a
    volume so large (1 m³) that its pressure, hence the flow, stays constant."""
    H = HydraulicParams.load("default").with_rails(3).to_array()
    rails = np.array([P_TANK, P_MID, P_HP])
    S = np.zeros(K.state_size(3))
    i = 1  # any chamber
    S[K.S_P + i] = p_chamber
    S[K.S_LV + i], S[K.S_IB + i] = fluid_state(p_chamber, H)
    y = np.zeros(3)
    y[rail] = 1.0
    hist = np.full((2, 4), rail, dtype=np.int64)
    flows, work, y_mean = np.zeros(3), np.zeros(3), np.zeros(3)
    K._chamber_interval(S, i, y, 1.0, 1.0, n, duration_s / n, 0.0, 0.01, hist, rails, H, flows, y_mean, work)
    assert abs(S[K.S_P + i] - p_chamber) < 1e-4 * p_chamber  # the pressure (and so the flow) held
    return {"in": S[K.S_E_IN], "drawn": S[K.S_E_GROSS], "returned": S[K.S_E_RETURN], "throttle": S[K.S_E_THROTTLE]}


@pytest.mark.parametrize(
    "p_chamber, rail, p_rail",
    [(50 * BAR, 1, P_MID), (50 * BAR, 2, P_HP), (150 * BAR, 1, P_MID), (150 * BAR, 2, P_HP), (50 * BAR, 0, P_TANK)],
)
def test_three_rail_energy_against_hand_calculation(p_chamber, rail, p_rail):
    t = 1e-3
    e = _chamber_energies(p_chamber, rail, t)
    q = GAIN * math.copysign(math.sqrt(abs(p_rail - p_chamber)), p_rail - p_chamber)  # into the chamber
    supply = rail > 0
    e_in = p_rail * q * t if supply else 0.0  # E = Σ_rails above the tank p_rail Q_rail Δt
    assert e["in"] == pytest.approx(e_in, rel=1e-4, abs=1e-12)
    assert e["drawn"] == pytest.approx(max(e_in, 0.0), rel=1e-4, abs=1e-12)
    assert e["returned"] == pytest.approx(0.0 if supply else -p_rail * q * t, rel=1e-4, abs=1e-12)
    assert e["throttle"] == pytest.approx((p_rail - p_chamber) * q * t, rel=1e-4)
    if rail == 1 and p_chamber > p_rail:
        assert e["in"] < 0  # pushing oil back into the middle rail is recuperation


def test_three_rail_episode_energy_and_w4_reward():
    """Over an episode only the tank receives "returned" energy (≈ 1 atm × volume: tiny and ≥ 0
    to within rounding), and the W4 reward term charges the same E_in."""
    env = KneeExoEnv(pressure_rails=3, noise="none", reward_weights=(0.0, 0.0, 0.0, 1.0))
    env.reset(seed=0)
    levels = env.plant.levels
    info, total = {}, 0.0
    for k in range(60):
        _, reward, _, _, info = env.step(levels.commands[[40, 30, 50, 45][k // 15 % 4]])
        total += reward
    assert info["energy_drawn"] > 1.0
    # the middle rail's draw is supply energy, not negative "returned" energy
    assert info["energy_returned"] > -0.01 * info["energy_drawn"]
    assert total == pytest.approx(-info["energy_in"], rel=1e-12)


def _force_key(cmd) -> tuple[Fraction, Fraction]:
    """With rails p_k = p_0 + kΔ, F = const + Δ (A_A (k_A − k_D/2) + A_B (k_C/2 − k_B)); A_A/A_B is
    irrational enough (5.03/2.20) that two commands give the same force iff both brackets agree."""
    ka, kb, kc, kd = (Fraction(int(k)) for k in cmd)
    return ka - kd / 2, kc / 2 - kb


def test_force_classes_count_distinct_forces_exactly():
    areas = [Fraction("5.03e-5"), Fraction("2.20e-5"), Fraction("2.20e-5"), Fraction("5.03e-5")]
    signs = [Fraction(1), Fraction(-1), Fraction(1, 2), Fraction(-1, 2)]
    rails = [Fraction("1.01325"), (Fraction("1.01325") + 200) / 2, Fraction(200)]
    forces = {
        sum(s * a * rails[k] for s, a, k in zip(signs, areas, cmd)) for cmd in itertools.product(range(3), repeat=4)
    }
    assert len(forces) == 49
    env = KneeExoEnv(pressure_rails=3)
    assert env.plant.levels.n_levels == 81 and env.plant.n_force_classes == 49
    keys = {_force_key(c) for c in env.plant.levels.commands}
    assert len(keys) == 49
    assert KneeExoEnv().plant.n_force_classes == 16  # two rails: every command its own force


def test_switch_count_on_a_hand_made_command_sequence():
    env = KneeExoEnv(pressure_rails=3, noise="none")
    _, info = env.reset(seed=0)
    c0 = [int(v) for v in info["valve_command"]]
    # from c0: same force by other commands ((k_A, k_D) → (k_A + 1, k_D + 2) or (k_B, k_C) → (k_B + 1,
    # k_C + 2) keep both brackets), then other forces
    same = [1, c0[1], c0[2], 2] if (c0[0], c0[3]) == (0, 0) else [0, c0[1], c0[2], 0]
    seq = [c0, same, same, [same[0], 1, 2, same[3]], [same[0], 0, 0, same[3]], [2, 0, 0, 2], [2, 0, 0, 2]]
    expected, prev, valve = 0, c0, np.zeros(4, dtype=int)
    for cmd in seq:
        expected += _force_key(cmd) != _force_key(prev)
        valve += np.array(cmd) != np.array(prev)
        prev = cmd
        info = env.step(np.array(cmd))[4]
        assert info["n_force_switches"] == expected
    np.testing.assert_array_equal(info["valve_switches"], valve)  # valve switches still count command changes
    assert expected < sum(1 for a, b in zip([c0, *seq], seq) if a != b)  # some command changes kept the force


def test_three_rail_energy_balance_closes():
    """Over a gait cycle with three rails: E_in = ΔE_stored + W_knee + E_throttle + E_returned (to
    1 % of the energy drawn), with the tank alone receiving the returned energy."""
    from test_integrator import stored_energy

    from baselines.nearest_level import NearestLevelController

    env = KneeExoEnv(pressure_rails=3, noise="none", grf="data")
    ctrl = NearestLevelController()
    obs, _ = env.reset(seed=0)
    ctrl.reset(0, env.describe())
    S0 = env._S.copy()
    rng = np.random.default_rng(1)
    levels = env.plant.levels
    while True:
        k = levels.index_of(ctrl.act(obs)) + int(rng.integers(-3, 4))
        obs, _, terminated, truncated, info = env.step(levels.commands[min(max(k, 0), levels.n_levels - 1)])
        assert not terminated
        if truncated:
            break
    S = env._S
    balance = (
        stored_energy(S, env.plant) - stored_energy(S0, env.plant) + S[K.S_W_MECH] + S[K.S_E_THROTTLE] + S[K.S_E_RETURN]
    )
    assert S[K.S_E_GROSS] > 10.0
    assert abs(S[K.S_E_IN] - balance) <= 0.01 * S[K.S_E_GROSS], (S[K.S_E_IN], balance, S[K.S_E_GROSS])
    assert abs(S[K.S_E_RETURN]) < 0.02 * S[K.S_E_GROSS]  # 1 atm × the oil volume sent to the tank
