"""Finite-control-set MPC (thesis §4.2): prediction model, cost units, solvers, controller, registry.

References: an independent enumeration of every level sequence with the state-space matrices of
Eq. 4.23 written out in numpy, the leg model's own K_hyd (``linear_knee_gain``), and the
environment's switching-loss function.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from baselines.fsa import chamber_volumes_at_knee, hydraulic_arrays
from baselines.mpc import (
    DEG2_PER_RAD2,
    MPCController,
    SequenceProblem,
    brute_force,
    differential_evolution,
    mpc_problem,
    sequence_cost,
    stage_accelerations,
)
from baselines.pd_fsa import observation_layout
from baselines.registry import CONTROLLERS, make_controller
from exo_env.env import KneeExoEnv
from exo_env.plant.hydraulics import HydraulicParams, force_levels, switching_energy
from exo_env.plant.leg import linear_knee_gain
from exo_harness.simulate import run_episode

TS = 0.01
LEVELS = force_levels(HydraulicParams())


def random_problem(rng, n_levels=16, nh=2, hold=False):
    """A random but plausible prediction problem (state, model, references, switching costs)."""
    forces = np.sort(rng.uniform(-1000, 1300, n_levels)) if n_levels != 16 else LEVELS.forces_n.copy()
    k_hyd = rng.uniform(2.0, 2.6)  # 1/J_eff [1/(kg m²)]
    ratio = rng.uniform(0.04, 0.09)  # dz1/dψ [m/rad]
    m_ext = rng.uniform(-60, 60)  # [N m]
    phi, dphi = rng.uniform(1.0, 2.2), rng.uniform(-5, 5)
    # references near what some level sequence reaches, so that the optimum is not at the table's end
    ref_phi = phi + TS * dphi * np.arange(1, nh + 1) + rng.normal(0, 0.01, nh)
    ref_dphi = dphi + rng.normal(0, 0.5, nh)
    k_prev = int(rng.integers(n_levels))
    switch = np.zeros((n_levels, n_levels))
    switch[:] = rng.uniform(0.0, 1.0, (n_levels, n_levels))
    np.fill_diagonal(switch, 0.0)
    w1, w2 = 10 ** rng.uniform(-2, 1), 10 ** rng.uniform(-1, 1)
    return dict(
        forces=forces,
        k_hyd=k_hyd,
        ratio=ratio,
        m_ext=m_ext,
        phi=phi,
        dphi=dphi,
        ref_phi=ref_phi,
        ref_dphi=ref_dphi,
        k_prev=k_prev,
        switch=switch,
        w1=w1,
        w2=w2,
        hold=hold,
    )


def enumerate_costs(p, all_moves=False):
    """Cost of every sequence from the discrete state space of Eq. 4.20–4.23 (numpy, no shortcuts)."""
    nh = len(p["ref_phi"])
    A = np.array([[1.0, TS], [0.0, 1.0]])
    B = np.array([0.0, TS * p["k_hyd"] * p["ratio"]])  # per newton of actuator force
    E = np.array([0.0, TS * p["k_hyd"]])  # per N·m of external torque
    out = {}
    for seq in itertools.product(range(len(p["forces"])), repeat=nh):
        x = np.array([p["phi"], p["dphi"]])
        cost = p["switch"][p["k_prev"], seq[0]]
        for n, k in enumerate(seq):
            x = A @ x + B * p["forces"][k] + E * p["m_ext"] * (1.0 if (n == 0 or p["hold"]) else 0.0)
            e_deg = math.degrees(p["ref_phi"][n] - x[0])
            cost += p["w1"] * e_deg**2 + p["w2"] * (p["ref_dphi"][n] - x[1]) ** 2
            if n > 0 and all_moves:
                cost += p["switch"][seq[n - 1], k]
        out[seq] = cost
    return out


def compiled_inputs(p):
    n = len(p["forces"])
    acc_first, acc_later = np.empty(n), np.empty(n)
    stage_accelerations(p["k_hyd"], p["ratio"], p["m_ext"], p["hold"], p["forces"], acc_first, acc_later)
    return acc_first, acc_later


def problem_of(p: dict, acc_first: np.ndarray, acc_later: np.ndarray, all_moves: bool) -> SequenceProblem:
    return SequenceProblem(
        p["phi"],
        p["dphi"],
        acc_first,
        acc_later,
        p["ref_phi"],
        p["ref_dphi"],
        p["switch"],
        p["k_prev"],
        all_moves,
        p["w1"] * DEG2_PER_RAD2,
        p["w2"],
        TS,
    )


# ------------------------------------------------------------------------------ model and cost
def test_sequence_cost_matches_the_state_space_model():
    rng = np.random.default_rng(0)
    for nh in (1, 2, 3):
        for hold in (False, True):
            p = random_problem(rng, nh=nh, hold=hold)
            acc_first, acc_later = compiled_inputs(p)
            costs = enumerate_costs(p, all_moves=True)
            for seq in list(costs)[:: max(1, len(costs) // 50)]:
                c = sequence_cost(np.array(seq), problem_of(p, acc_first, acc_later, True))
                assert c == pytest.approx(costs[seq], rel=1e-10, abs=1e-12)


def test_weights_are_per_degree_squared_and_per_rad_s_squared():
    # one step, a pure 1° angle error: cost W1; a pure 1 rad/s rate error: cost W2
    acc = np.zeros(1)
    switch = np.zeros((1, 1))
    seq = np.zeros(1, dtype=np.int64)
    ref_phi = np.array([1.0 + math.radians(1.0)])
    rate = np.array([0.0])
    problem = SequenceProblem(1.0, 0.0, acc, acc, ref_phi, rate, switch, 0, False, 10 * DEG2_PER_RAD2, 1.0, TS)
    c = sequence_cost(seq, problem)
    assert c == pytest.approx(10.0)
    c = sequence_cost(
        seq, SequenceProblem(1.0, 0.0, acc, acc, np.array([1.0]), np.array([1.0]), switch, 0, False, 0.0, 3.0, TS)
    )
    assert c == pytest.approx(3.0)


@pytest.mark.parametrize("switch_cost, expected, cost", [(7.0, (1, 1), 7.25), (7.5, (0, 1), 7.5631)])
def test_brute_force_on_a_two_level_case_by_hand(switch_cost, expected, cost):
    """Levels 0 / 1 accelerate the shank at -100 / +100 rad/s², Ts = 10 ms, from φ = 1 rad at rest;
    references φ* = (1.00, 1.01) rad, φ̇* = (1.0, 1.5) rad/s, W1 = 1 /deg², W2 = 1 /(rad/s)²,
    previous level 0, leaving it costs ``switch_cost``. φ(k+1) = φ + Ts φ̇, φ̇(k+1) = φ̇ + Ts a:
    (1, 1): φ = (1.00, 1.01), φ̇ = (1, 2): cost = switch + 0.5² = switch + 0.25;
    (0, 1): φ = (1.00, 0.99), φ̇ = (-1, 0): cost = 2² + 1.5² + (0.02 rad = 1.1459°)² = 7.5631;
    (0, 0) and (1, 0) cost more (17.56, switch + 2.25). So (1, 1) below a switching cost of
    7.3131, (0, 1) above."""
    acc = np.array([-100.0, 100.0])
    switch = np.array([[0.0, switch_cost], [switch_cost, 0.0]])
    best = np.zeros(2, dtype=np.int64)
    problem = SequenceProblem(
        1.0, 0.0, acc, acc, np.array([1.0, 1.01]), np.array([1.0, 1.5]), switch, 0, False, DEG2_PER_RAD2, 1.0, TS
    )
    c = brute_force(problem, best)
    assert tuple(best) == expected
    assert c == pytest.approx(cost, abs=1e-4)


# ------------------------------------------------------------------------------------ solvers
@pytest.mark.parametrize("nh", [1, 2, 3])
@pytest.mark.parametrize("all_moves", [False, True])
def test_brute_force_returns_the_exact_minimiser(nh, all_moves):
    rng = np.random.default_rng(10 + nh)
    n_states = 40 if nh < 3 else 8
    for _ in range(n_states):
        p = random_problem(rng, nh=nh, hold=bool(rng.integers(2)))
        acc_first, acc_later = compiled_inputs(p)
        best = np.zeros(nh, dtype=np.int64)
        cost = brute_force(problem_of(p, acc_first, acc_later, all_moves), best)
        costs = enumerate_costs(p, all_moves)
        expected = min(costs, key=lambda s: (costs[s], s))  # ties: the lexicographically first
        assert cost == pytest.approx(costs[expected], rel=1e-10)
        assert tuple(best) == expected or costs[tuple(best)] == pytest.approx(costs[expected], rel=1e-12)


def test_de_never_beats_brute_force_on_random_states():
    rng = np.random.default_rng(3)
    state = np.array([0x9E3779B97F4A7C15], dtype=np.uint64)
    for _ in range(300):
        p = random_problem(rng, nh=2)
        acc_first, acc_later = compiled_inputs(p)
        problem = problem_of(p, acc_first, acc_later, False)
        best_bf = np.zeros(2, dtype=np.int64)
        c_bf = brute_force(problem, best_bf)
        best_de = np.zeros(2, dtype=np.int64)
        warm = np.full(2, p["k_prev"], dtype=np.int64)
        c_de = differential_evolution(problem, warm, 4, 0.7, 0.9, 1000, state, best_de)
        costs = enumerate_costs(p)
        assert c_de == pytest.approx(costs[tuple(best_de)], rel=1e-10)  # the reported cost is the sequence's
        assert c_de >= c_bf - 1e-9 * max(1.0, abs(c_bf))


def test_de_finds_the_optimum_on_most_states_of_an_episode(env):
    # states met in closed loop (brute force drives; DE decides alongside with its own warm start)
    obs, _ = env.reset(seed=0)
    bf, de = MPCController("brute"), MPCController("de")
    bf.reset(0, env.describe())
    de.reset(0, env.describe())
    hits = n = 0
    while True:
        action = bf.act(obs)
        de.act(obs)
        assert de.last_cost >= bf.last_cost - 1e-9
        hits += de.last_cost <= bf.last_cost + 1e-9
        n += 1
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert hits >= 0.55 * n, f"DE found the optimum on only {hits}/{n} states"


def test_de_population_keeps_levels_in_range_with_three_rails():
    # 81 levels, NH = 3: every returned level lies in the table
    rng = np.random.default_rng(4)
    state = np.array([12345], dtype=np.uint64)
    for _ in range(20):
        p = random_problem(rng, n_levels=81, nh=3)
        acc_first, acc_later = compiled_inputs(p)
        best = np.zeros(3, dtype=np.int64)
        differential_evolution(
            problem_of(p, acc_first, acc_later, False),
            np.full(3, p["k_prev"], dtype=np.int64),
            6,
            0.7,
            0.9,
            200,
            state,
            best,
        )
        assert np.all((best >= 0) & (best < 81))


# ---------------------------------------------------------------------- controller on the env
@pytest.fixture(scope="module")
def env():
    return KneeExoEnv(noise="small", torque_sensor=True, grf="model", preview_steps=2)


def test_problem_from_observation_uses_the_leg_model_and_measurements(env):
    obs, _ = env.reset(seed=0)
    d = env.describe()
    ctl = MPCController("brute")
    ctl.reset(0, d)
    n = d.observation_names
    g = lambda name: float(obs[n.index(name)])  # noqa: E731
    ix = observation_layout(d, 2)
    n_lv = len(d.force_levels.forces_n)
    acc_first, acc_later, vol = np.empty(n_lv), np.empty(n_lv), np.empty(4)
    ref_phi, ref_dphi, switch = np.empty(2), np.empty(2), np.zeros((n_lv, n_lv))
    H, rails, beta0 = hydraulic_arrays(d.hydraulics)
    k_prev = mpc_problem(
        obs,
        ix,
        ctl._Q,
        ctl._model._replace(H=H, rails=rails, beta0=beta0, n_rails=2),  # the hydraulics recomputed here
        vol,
        acc_first,
        acc_later,
        ref_phi,
        ref_dphi,
        switch,
    )
    k_hyd = linear_knee_gain(g("foot_angle"), g("shank_angle"), d.leg)
    expected = k_hyd * (g("transmission_ratio") * d.force_levels.forces_n + g("ext_torque"))
    np.testing.assert_allclose(acc_first, expected, rtol=1e-5)
    np.testing.assert_allclose(acc_later, k_hyd * g("transmission_ratio") * d.force_levels.forces_n, rtol=1e-5)
    np.testing.assert_allclose(ref_phi, [g("shank_angle_ref_p1"), g("shank_angle_ref_p2")])
    np.testing.assert_allclose(ref_dphi, [g("shank_rate_ref_p1"), g("shank_rate_ref_p2")])
    prev_cmd = np.array([int(g(f"valve_{c}")) for c in "abcd"])
    assert k_prev == d.force_levels.index_of(prev_cmd)
    expected_vol = np.empty(4)
    chamber_volumes_at_knee(g("knee_angle"), ctl._model.T, H, expected_vol)
    e_sh = [switching_energy(prev_cmd, d.force_levels.commands[k], expected_vol, d.hydraulics) for k in range(n_lv)]
    np.testing.assert_allclose(switch[k_prev], ctl.w_switch * np.array(e_sh), rtol=1e-9)


def test_controller_returns_rail_indices_and_runs_an_episode(env):
    ctl = make_controller("mpc-brute")
    assert ctl.name == "mpc-brute"
    res = run_episode(env, ctl, seed=1)
    assert res.terminated_by == ""
    assert res.metrics["max_abs_pos_err_deg"] < 3.0
    obs, _ = env.reset(seed=1)
    ctl.reset(1, env.describe())
    a = ctl.act(obs)
    assert a.dtype == np.int64 and a.shape == (4,) and np.all((a >= 0) & (a <= 1))
    assert a.tolist() == env.describe().force_levels.commands[ctl.last_sequence[0]].tolist()


def test_controller_decision_matches_brute_force_on_the_observation(env):
    # the applied level is the first element of the exact minimiser of the documented cost
    obs, _ = env.reset(seed=2)
    ctl = MPCController("brute", w_angle=0.2, w_rate=2.0, w_switch=0.5)
    ctl.reset(2, env.describe())
    ctl.act(obs)
    seq = ctl.last_sequence
    d = env.describe()
    n = d.observation_names
    g = lambda name: float(obs[n.index(name)])  # noqa: E731
    k_hyd = linear_knee_gain(g("foot_angle"), g("shank_angle"), d.leg)
    prev_cmd = np.array([int(g(f"valve_{c}")) for c in "abcd"])
    vol = np.empty(4)
    chamber_volumes_at_knee(g("knee_angle"), ctl._model.T, d.hydraulics.to_array(), vol)
    switch = np.zeros((16, 16))
    k_prev = d.force_levels.index_of(prev_cmd)
    switch[k_prev] = [0.5 * switching_energy(prev_cmd, c, vol, d.hydraulics) for c in d.force_levels.commands]
    p = dict(
        forces=d.force_levels.forces_n,
        k_hyd=k_hyd,
        ratio=g("transmission_ratio"),
        m_ext=g("ext_torque"),
        phi=g("shank_angle"),
        dphi=g("shank_rate"),
        ref_phi=[g("shank_angle_ref_p1"), g("shank_angle_ref_p2")],
        ref_dphi=[g("shank_rate_ref_p1"), g("shank_rate_ref_p2")],
        k_prev=k_prev,
        switch=switch,
        w1=0.2,
        w2=2.0,
        hold=False,
    )
    costs = enumerate_costs(p)
    best = min(costs, key=costs.get)
    assert costs[tuple(seq)] == pytest.approx(costs[best], rel=1e-5)
    assert ctl.last_cost == pytest.approx(costs[best], rel=1e-5)


def test_de_controller_is_seeded(env):
    obs, _ = env.reset(seed=0)
    runs = []
    for seed in (7, 7):
        ctl = make_controller("mpc-de", de_iterations=50)
        ctl.reset(seed, env.describe())
        runs.append([ctl.act(obs).tolist() + ctl.last_sequence.tolist() for _ in range(20)])
    assert runs[0] == runs[1]


def test_horizon_needs_preview_steps():
    env = KneeExoEnv(noise="none", preview_steps=1)
    with pytest.raises(ValueError, match="preview_steps"):
        MPCController("brute", horizon=2).reset(0, env.describe())


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(optimizer="newton"), "optimizer"),
        (dict(horizon=0), "horizon"),
        (dict(w_angle=-1.0), "w_angle"),
        (dict(de_population=3), "de_population"),
        (dict(ext_torque_model="x"), "ext_torque_model"),
        (dict(knee_gain=0.0), "knee_gain"),
        (dict(horizon=5), "brute force"),
    ],
)
def test_bad_parameters_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MPCController(**kwargs)


def test_act_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="reset"):
        MPCController().act(np.zeros(23, dtype=np.float32))


# ------------------------------------------------------------------------------------- registry
def test_registry_names_and_errors():
    assert (
        {"pd-fsa1", "pd-fsa2", "mpc-brute", "mpc-de", "mpc-long"}
        <= set(CONTROLLERS)
        <= {"pd-fsa1", "pd-fsa2", "mpc-brute", "mpc-de", "mpc-long", "ppo"}
    )  # ppo: with a shipped policy and the RL extras
    for name in CONTROLLERS:
        ctl = make_controller(name)
        assert ctl.name == name
    assert make_controller("mpc-de", de_iterations=10).de_iterations == 10
    with pytest.raises(ValueError, match="mpc-brute, mpc-de, mpc-long, pd-fsa1, pd-fsa2"):
        make_controller("mpc")


def test_disturbance_gain_validation_and_default_is_the_thesis_model():
    from baselines.mpc import MPCController

    for bad in (-0.1, 1.5, True, "x"):
        with pytest.raises(ValueError, match="disturbance_gain"):
            MPCController(disturbance_gain=bad)
    env = KneeExoEnv(noise="small", preview_steps=2)
    results = []
    for gain in (0.0, 0.0, 0.2):
        obs, _ = env.reset(seed=3)
        ctl = MPCController(disturbance_gain=gain)
        ctl.reset(3, env.describe())
        actions = []
        for _ in range(60):
            a = ctl.act(obs)
            actions.append(a)
            obs, *_ = env.step(a)
        results.append(np.array(actions))
    assert np.array_equal(results[0], results[1])
    assert not np.array_equal(results[0], results[2])  # the estimate changes the decisions
