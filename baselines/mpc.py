"""Finite-control-set MPC over the force levels (thesis §4.2): linear prediction model, cost, solvers.

Prediction model (thesis Eq. 4.20–4.23, in our frame φ̈2 = K_hyd (M_hyd + M_ext))::

    φ2(k+n+1)  = φ2(k+n) + Ts φ̇2(k+n)
    φ̇2(k+n+1) = φ̇2(k+n) + Ts K_hyd (dz1/dψ F[s_n] + M_ext δ_n)

from the measured φ2, φ̇2, with dz1/dψ measured at step k and held over the horizon, K_hyd =
1/J_eff at the measured foot and shank angles (or a fixed value), s = (s_0 … s_{NH-1}) the
candidate level sequence and F[s] its steady-state forces. The measured external torque M_ext
enters the first prediction step only (δ_0 = 1, δ_n = 0 after: the thesis's choice, "the
external torque at the future time steps cannot be known"), or every step
(``ext_torque_model="hold"``). Without a torque sensor M_ext is taken as 0 (thesis Table 6.1,
``no_sensor_ext_torque="zero"``) or as its nominal value along the reference (``"reference"``,
see :mod:`baselines.pd_fsa`).

Cost (thesis Eq. 4.27)::

    S(s) = Σ_{n=1..NH} [ W1 (φ2*(k+n) - φ2(k+n))² + W2 (φ̇2*(k+n) - φ̇2(k+n))² ] + W3 E_sh(k_prev → s_0)

with the references previewed in the observation (``shank_angle_ref_pN``, ``shank_rate_ref_pN``;
make the environment with ``preview_steps >= NH``). Units of the weights (the same as the
environment's reward): W1 per degree² of angle error, W2 per (rad/s)² of rate error, W3 per J of
switching loss (Eq. 4.17 with the chamber volumes at the measured knee angle). k_prev is the
level of the previous valve command (observation ``valve_a .. valve_d``).

Solvers (compiled with numba):

* brute force: every one of the N_F^NH sequences (256 for NH = 2), depth-first with shared
  prefixes; the exact minimiser (ties: the lexicographically first sequence).
* differential evolution (thesis §4.2.3, Fig. 4.13): NP = 4 target vectors initialised at the
  levels N_F, ¾N_F, the previous solution and ¼N_F (1-based; levels 16, 12, prev, 4 for 16
  levels), mutation ``t1 + F (t_min - t1) + F (t2 - t3)`` with three distinct random others,
  rounded and clipped to the level range, binomial crossover with CR (at least one entry from
  the mutant), greedy selection after each sweep over the population, a fixed number of
  iterations (1000 in the thesis); the best vector is kept as the next call's warm start. Its
  random stream is the controller's own (xorshift64*), seeded at ``reset``. With NP = 4 the
  population soon collapses onto one vector (the rounded difference terms vanish) and later
  iterations change nothing, so DE misses the optimum often: on the states of an episode it
  finds the brute-force optimum in about two thirds of the decisions (never a better one).

Defaults: the thesis's Table 4.3 (Ts = 10 ms from the environment, NH = 2, W3 = 0.75, NP = 4,
F = 0.7, CR = 0.9, 1000 iterations) except the tracking weights, re-tuned for this plant by the
thesis's procedure (§4.2.4; embedded gait, nominal scenario: small noise, torque sensor,
contact-model GRF; means over seeds 0–49): W1 = 0.15 per deg², W2 = 3 per (rad/s)² instead of
W1 = 10, W2 = 1. Why: with W1 = 10 per deg² the two-step position term makes the MPC nearly
dead-beat (its implied position-loop natural frequency is ≈ 90 rad/s at Ts = 10 ms), so each
sample of the 0.57° (1σ) angle noise is answered with ≈ 30 N·m of torque: 100 force switches,
135 J and 0.61 rad/s rate error per cycle, against 59 switches and 0.20 rad/s without noise.
The sweeps: (1) W3 = 0, W2 = 1, W1 from 0.01 to 10 per deg²: the angle error falls until
W1 ≈ 1 (0.43°) but the rate error, the energy and the switching rise from W1 ≈ 0.1 on (0.16 →
0.61 rad/s, 109 → 158 J); a ratio W1/W2 = 0.05 (rad/s)²/deg² was kept (W1 = 0.03–0.1
keeps the rate error near its minimum). (2) W3 swept 0.05–0.4 per J (at W2 = 1) for the fewest force
switches that keep the tracking close to the reactive baseline and inside ±3°: W3/W2 = 0.25
(e_φ 0.82°, e_φ̇ 0.15 rad/s, 26 J, 25 switches, max 2.0°); beyond 0.28 the MPC holds levels
too long and the angle error jumps (W3/W2 = 0.3: 1.2°, max 4.8°). Scaled so that W3 keeps the
thesis's 0.75: W1 = 0.15, W2 = 3, W3 = 0.75 (the cost is invariant to a common factor).
``disturbance_gain`` (0 = off, the thesis's model) adds an offset-free estimate: the
acceleration the model missed over the last period, low-passed with this gain, is added to every
prediction step. It removes the ≈ 1° stance offset (nominal, seeds 0–4: angle error 0.91° →
0.56° at 0.2) but the switching and the GRF-moment error rise (22.8 → 24.0, 9.0 → 11.7 N·m); a
sweep over it and W1, W2, W3 found no setting that beats PD + FSA2 on all five metrics either.
``ext_torque_model="hold"`` and charging every move's switching loss
(``switch_cost_moves="all"``) were tried and track worse at equal switching.

Against the re-tuned PD + FSA2 (:mod:`baselines.pd_fsa`) on this plant the MPC tracks the rate
better and draws less energy, but needs a few more force switches (25 against 22 per cycle) and
tracks the angle slightly worse (0.82° against 0.74°); no weight setting of a 300-point random
search (W1, W2, W3 log-uniform, both M_ext models) beat PD + FSA2 on all five metrics at NH = 2.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from baselines.base import check_choices
from baselines.fsa import ModelArrays, chamber_volumes_at_knee, model_arrays, switching_energies
from baselines.pd_fsa import (
    NO_SENSOR_MODES,
    OB_ANGLE,
    OB_KNEE_ANGLE,
    OB_PREVIEW,
    OB_RATE,
    OB_RATIO,
    external_torque,
    knee_inertia,
    observation_layout,
    previous_level,
)
from exo_env.env import EnvDescription

OPTIMIZERS = ("brute", "de")
EXT_TORQUE_MODELS = ("first", "hold")
SWITCH_COST_MOVES = ("first", "all")
DEG2_PER_RAD2 = (180.0 / math.pi) ** 2

# --- parameter array of the compiled step -------------------------------------------------------
Q_W1, Q_W2, Q_W3, Q_TS, Q_NH, Q_GAIN, Q_BETA, Q_NOSENSOR, Q_HOLD = range(9)
Q_OPT, Q_NP, Q_F, Q_CR, Q_ITER, Q_ALLMOVES, Q_DIST = 9, 10, 11, 12, 13, 14, 15
Q_SIZE = 16


# ---------------------------------------------------------------------------------------------
# Model and cost
# ---------------------------------------------------------------------------------------------
class SequenceProblem(NamedTuple):
    """One decision's problem over the level sequences s_0 … s_{NH-1} (cost S, Eq. 4.27), as the
    compiled search functions take it."""

    phi: float  # shank angle φ2 now [rad]
    dphi: float  # its rate [rad/s]
    acc_first: np.ndarray  # (N_F,) shank acceleration of each level in the first period [rad/s²]
    acc_later: np.ndarray  # (N_F,) the same in the later periods [rad/s²]
    ref_phi: np.ndarray  # (NH,) reference angle at the end of each period [rad]
    ref_dphi: np.ndarray  # (NH,) reference rate [rad/s]
    switch_cost: np.ndarray  # (N_F, N_F) W3 E_sh(x → y)
    k_prev: int  # the level applied now
    all_moves: bool  # charge every move s_{n-1} → s_n (else only the first, k_prev → s_0)
    w1_rad: float  # W1 in 1/rad² (W1 · (180/π)²)
    w2: float  # W2 [1/(rad/s)²]
    ts: float  # control period Ts [s]


@numba.njit(cache=True)
def stage_accelerations(
    k_hyd: float,
    ratio: float,
    m_ext: float,
    hold_ext: bool,
    forces: np.ndarray,
    acc_first: np.ndarray,
    acc_later: np.ndarray,
    acc_bias: float = 0.0,
) -> None:
    """Predicted φ̈2 [rad/s²] per level: ``acc_first`` for the first prediction step (with M_ext),
    ``acc_later`` for the later ones (with M_ext only if ``hold_ext``); ``acc_bias`` is the
    estimated model error (an acceleration, see ``MPCController(disturbance_gain=...)``)."""
    m_later = m_ext if hold_ext else 0.0
    for k in range(forces.shape[0]):
        m_hyd = ratio * forces[k]  # M_hyd = dz1/dψ F_hyd
        acc_first[k] = k_hyd * (m_hyd + m_ext) + acc_bias
        acc_later[k] = k_hyd * (m_hyd + m_later) + acc_bias


@numba.njit(cache=True)
def sequence_cost(seq: np.ndarray, problem: SequenceProblem) -> float:
    """Cost S (Eq. 4.27) of the level sequence ``seq`` (:class:`SequenceProblem`)."""
    phi, dphi, acc_first, acc_later, ref_phi, ref_dphi, switch_cost, k_prev, all_moves, w1_rad, w2, ts = problem
    cost = switch_cost[k_prev, seq[0]]
    for n in range(seq.shape[0]):
        if n > 0 and all_moves:
            cost += switch_cost[seq[n - 1], seq[n]]
        acc = acc_first[seq[n]] if n == 0 else acc_later[seq[n]]
        phi, dphi = phi + ts * dphi, dphi + ts * acc
        ea = ref_phi[n] - phi
        er = ref_dphi[n] - dphi
        cost += w1_rad * ea * ea + w2 * er * er
    return cost


@numba.njit(cache=True)
def brute_force(problem: SequenceProblem, best_seq: np.ndarray) -> float:
    """Exact minimiser of S over all N_F^NH sequences (NH = ``best_seq.shape[0]``), written into
    ``best_seq``; returns its cost. Depth-first: a prefix's state and cost are computed once."""
    phi, dphi, acc_first, acc_later, ref_phi, ref_dphi, switch_cost, k_prev, all_moves, w1_rad, w2, ts = problem
    nh = best_seq.shape[0]
    n = acc_first.shape[0]
    idx = np.zeros(nh, dtype=np.int64)
    st_phi = np.empty(nh + 1)
    st_dphi = np.empty(nh + 1)
    st_cost = np.empty(nh + 1)
    st_phi[0], st_dphi[0], st_cost[0] = phi, dphi, 0.0
    best = np.inf
    d0 = 0
    while True:
        for d in range(d0, nh):
            k = idx[d]
            acc = acc_first[k] if d == 0 else acc_later[k]
            p = st_phi[d] + ts * st_dphi[d]
            v = st_dphi[d] + ts * acc
            ea = ref_phi[d] - p
            er = ref_dphi[d] - v
            c = st_cost[d] + w1_rad * ea * ea + w2 * er * er
            if d == 0:
                c += switch_cost[k_prev, k]
            elif all_moves:
                c += switch_cost[idx[d - 1], k]
            st_phi[d + 1], st_dphi[d + 1], st_cost[d + 1] = p, v, c
        if st_cost[nh] < best:
            best = st_cost[nh]
            best_seq[:] = idx
        # odometer: advance the last digit that can still move
        d = nh - 1
        while d >= 0 and idx[d] == n - 1:
            idx[d] = 0
            d -= 1
        if d < 0:
            break
        idx[d] += 1
        d0 = d
    return best


# ---------------------------------------------------------------------------------------------
# Differential evolution
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True, inline="always")
def _next_u64(rng: np.ndarray) -> np.uint64:
    """xorshift64* step on the 1-element uint64 state ``rng``."""
    x = rng[0]
    x ^= x >> np.uint64(12)
    x ^= x << np.uint64(25)
    x ^= x >> np.uint64(27)
    rng[0] = x
    return x * np.uint64(2685821657736338717)


@numba.njit(cache=True, inline="always")
def _uniform(rng: np.ndarray) -> float:
    """Uniform in [0, 1) with 53 random bits."""
    return float(_next_u64(rng) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@numba.njit(cache=True, inline="always")
def _randint(rng: np.ndarray, n: int) -> int:
    """Uniform integer in [0, n)."""
    return min(int(_uniform(rng) * n), n - 1)


@numba.njit(cache=True)
def differential_evolution(
    problem: SequenceProblem,
    warm: np.ndarray,
    n_pop: int,
    f_mut: float,
    cr: float,
    n_iter: int,
    rng: np.ndarray,
    best_seq: np.ndarray,
) -> float:
    """The thesis's DE (Fig. 4.13) over level sequences of length NH = ``warm.shape[0]``.

    ``warm`` is the previous solution (a population member), ``n_pop`` >= 4 the population size
    NP, ``f_mut`` the mutation constant F, ``cr`` the crossover probability CR, ``n_iter`` the
    iteration count, ``rng`` the 1-element uint64 random state (advanced). Writes the best
    sequence into ``best_seq`` and returns its cost.
    """
    nh = warm.shape[0]
    n = problem.acc_first.shape[0]
    pop = np.empty((n_pop, nh), dtype=np.int64)
    trial = np.empty((n_pop, nh), dtype=np.int64)
    cost = np.empty(n_pop)
    cost_trial = np.empty(n_pop)
    # initial population (Eq. 4.28, 1-based levels N, 3N/4, previous, N/4)
    top, upper, lower = n - 1, int(math.floor(0.75 * n + 0.5)) - 1, int(math.floor(0.25 * n + 0.5)) - 1
    for i in range(n_pop):
        for j in range(nh):
            if i == 0:
                pop[i, j] = top
            elif i == 1:
                pop[i, j] = upper
            elif i == 2:
                pop[i, j] = warm[j]
            elif i == 3:
                pop[i, j] = lower
            else:
                pop[i, j] = _randint(rng, n)
        cost[i] = sequence_cost(pop[i], problem)
    i_best = 0
    for i in range(1, n_pop):
        if cost[i] < cost[i_best]:
            i_best = i
    others = np.empty(n_pop - 1, dtype=np.int64)
    for _ in range(n_iter):
        for i in range(n_pop):
            # three distinct members other than i (partial Fisher–Yates over the others)
            m = 0
            for r in range(n_pop):
                if r != i:
                    others[m] = r
                    m += 1
            for a in range(3):
                b = a + _randint(rng, n_pop - 1 - a)
                others[a], others[b] = others[b], others[a]
            r1, r2, r3 = others[0], others[1], others[2]
            j_rand = _randint(rng, nh)
            for j in range(nh):
                v = pop[r1, j] + f_mut * (pop[i_best, j] - pop[r1, j]) + f_mut * (pop[r2, j] - pop[r3, j])
                level = min(max(int(math.floor(v + 0.5)), 0), n - 1)  # rounded into the level range
                if _uniform(rng) < cr or j == j_rand:
                    trial[i, j] = level
                else:
                    trial[i, j] = pop[i, j]
            cost_trial[i] = sequence_cost(trial[i], problem)
        for i in range(n_pop):
            if cost_trial[i] < cost[i]:
                pop[i, :] = trial[i]
                cost[i] = cost_trial[i]
        for i in range(n_pop):
            if cost[i] < cost[i_best]:
                i_best = i
    best_seq[:] = pop[i_best]
    return cost[i_best]


# ---------------------------------------------------------------------------------------------
# One decision from an observation
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def mpc_problem(
    obs: np.ndarray,
    ix: np.ndarray,
    Q: np.ndarray,
    model: ModelArrays,
    vol: np.ndarray,
    acc_first: np.ndarray,
    acc_later: np.ndarray,
    ref_phi: np.ndarray,
    ref_dphi: np.ndarray,
    switch_cost: np.ndarray,
) -> int:
    """Fill the prediction model, the references and the switching costs ``switch_cost[x, y]`` =
    W3 E_sh(x → y) (row k_prev only, unless every move is charged) for observation ``obs``;
    returns k_prev, the level of the previous valve command. ``model``: the nominal model."""
    L, T, H, forces, commands, rails, beta0, n_rails, level_of_code = model
    j_eff = knee_inertia(obs, ix, L, Q[Q_GAIN])
    m_ext = external_torque(obs, ix, j_eff, Q[Q_BETA], int(Q[Q_NOSENSOR]))
    stage_accelerations(1.0 / j_eff, obs[ix[OB_RATIO]], m_ext, Q[Q_HOLD] > 0.5, forces, acc_first, acc_later, Q[Q_DIST])
    for n in range(ref_phi.shape[0]):
        ref_phi[n] = obs[ix[OB_PREVIEW + 2 * n]]
        ref_dphi[n] = obs[ix[OB_PREVIEW + 2 * n + 1]]
    k_prev = previous_level(obs, ix, n_rails, level_of_code)
    chamber_volumes_at_knee(obs[ix[OB_KNEE_ANGLE]], T, H, vol)
    n = forces.shape[0]
    w3 = Q[Q_W3]
    for x in range(n):
        if x == k_prev or Q[Q_ALLMOVES] > 0.5:
            row = switch_cost[x]
            switching_energies(x, commands, rails, vol, beta0, row)
            for y in range(n):
                row[y] *= w3
    return k_prev


@numba.njit(cache=True)
def mpc_step(
    obs: np.ndarray,
    ix: np.ndarray,
    Q: np.ndarray,
    L: np.ndarray,
    T: np.ndarray,
    H: np.ndarray,
    forces: np.ndarray,
    commands: np.ndarray,
    rails: np.ndarray,
    beta0: float,
    n_rails: int,
    level_of_code: np.ndarray,
    work: np.ndarray,
    switch_cost: np.ndarray,
    warm: np.ndarray,
    rng: np.ndarray,
    best_seq: np.ndarray,
    started: np.ndarray,
) -> float:
    """One MPC decision: builds the problem and solves it; the sequence lands in ``best_seq``
    (``best_seq[0]`` is the level to apply) and its cost is returned. ``work`` is scratch
    (>= 2 N_F + 2 NH + 4 floats), ``switch_cost`` an N_F x N_F scratch matrix; ``warm`` the DE
    warm start (updated); ``started[0]`` 0 on the first call of an episode (the warm start is
    then the previous valve command's level)."""
    n = forces.shape[0]
    nh = best_seq.shape[0]
    acc_first, acc_later = work[:n], work[n : 2 * n]
    ref_phi, ref_dphi = work[2 * n : 2 * n + nh], work[2 * n + nh : 2 * n + 2 * nh]
    vol = work[2 * n + 2 * nh : 2 * n + 2 * nh + 4]
    model = ModelArrays(L, T, H, forces, commands, rails, beta0, n_rails, level_of_code)
    k_prev = mpc_problem(
        obs,
        ix,
        Q,
        model,
        vol,
        acc_first,
        acc_later,
        ref_phi,
        ref_dphi,
        switch_cost,
    )
    phi, dphi = float(obs[ix[OB_ANGLE]]), float(obs[ix[OB_RATE]])
    w1_rad, w2, ts = Q[Q_W1] * DEG2_PER_RAD2, Q[Q_W2], Q[Q_TS]
    all_moves = Q[Q_ALLMOVES] > 0.5
    problem = SequenceProblem(
        phi, dphi, acc_first, acc_later, ref_phi, ref_dphi, switch_cost, k_prev, all_moves, w1_rad, w2, ts
    )
    if Q[Q_OPT] < 0.5:
        return brute_force(problem, best_seq)
    if started[0] == 0:
        warm[:] = k_prev
        started[0] = 1
    cost = differential_evolution(
        problem,
        warm,
        int(Q[Q_NP]),
        Q[Q_F],
        Q[Q_CR],
        int(Q[Q_ITER]),
        rng,
        best_seq,
    )
    warm[:] = best_seq
    return cost


class MPCController:
    """Finite-control-set MPC (thesis §4.2) with a brute-force or differential-evolution search.

    Parameters (units):
        optimizer: ``"brute"`` (exact) or ``"de"`` (differential evolution).
        horizon: prediction horizon NH [control periods] (thesis 2; needs preview_steps >= NH).
        w_angle: W1 per degree² of shank-angle error (thesis 10; re-tuned 0.15, see above).
        w_rate: W2 per (rad/s)² of shank-rate error (thesis 1; re-tuned 3).
        w_switch: W3 per J of switching loss E_sh (thesis 0.75).
        knee_gain: fixed K_hyd = 1/J_eff [1/(kg·m²)], or None to evaluate it at the measured foot
            and shank angles every period.
        ext_torque_model: ``"first"`` (M_ext in the first prediction step only, thesis) or
            ``"hold"`` (held over the horizon).
        switch_cost_moves: ``"first"`` (W3 E_sh of the first move only, Eq. 4.27) or ``"all"``
            (of every move along the sequence).
        no_sensor_ext_torque: M_ext without a torque sensor: ``"zero"`` (thesis Table 6.1) or
            ``"reference"`` (nominal value along the reference).
        de_population: NP (>= 4; thesis 4). de_mutation: F (thesis 0.7).
        de_crossover: CR (thesis 0.9). de_iterations: iterations per decision (thesis 1000).
    """

    def __init__(
        self,
        optimizer: str = "brute",
        horizon: int = 2,
        w_angle: float = 0.15,
        w_rate: float = 3.0,
        w_switch: float = 0.75,
        knee_gain: float | None = None,
        ext_torque_model: str = "first",
        no_sensor_ext_torque: str = "zero",
        switch_cost_moves: str = "first",
        de_population: int = 4,
        de_mutation: float = 0.7,
        de_crossover: float = 0.9,
        de_iterations: int = 1000,
        disturbance_gain: float = 0.0,
    ) -> None:
        check_choices(
            optimizer=(optimizer, OPTIMIZERS),
            ext_torque_model=(ext_torque_model, EXT_TORQUE_MODELS),
            no_sensor_ext_torque=(no_sensor_ext_torque, NO_SENSOR_MODES),
            switch_cost_moves=(switch_cost_moves, SWITCH_COST_MOVES),
        )
        if not isinstance(horizon, (int, np.integer)) or not 1 <= horizon <= 8:
            raise ValueError(f"horizon must be an integer in [1, 8], got {horizon!r}")
        for name, v in (
            ("w_angle", w_angle),
            ("w_rate", w_rate),
            ("w_switch", w_switch),
            ("de_mutation", de_mutation),
            ("de_crossover", de_crossover),
        ):
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if not isinstance(de_population, (int, np.integer)) or de_population < 4:
            raise ValueError(f"de_population must be an integer >= 4, got {de_population!r}")
        if not isinstance(de_iterations, (int, np.integer)) or de_iterations < 0:
            raise ValueError(f"de_iterations must be an integer >= 0, got {de_iterations!r}")
        valid_gain = isinstance(knee_gain, (int, float)) and math.isfinite(knee_gain) and knee_gain > 0
        if knee_gain is not None and not valid_gain:
            raise ValueError(f"knee_gain must be None or a positive number [1/(kg m^2)], got {knee_gain!r}")
        if optimizer == "brute" and horizon > 4:
            raise ValueError(f"brute force over 16^{horizon} sequences is too slow for control; use optimizer='de'")
        self.name = f"mpc-{optimizer}"
        self.optimizer = optimizer
        self.horizon = int(horizon)
        self.required_preview_steps = self.horizon  # the env must preview the reference this far
        if isinstance(disturbance_gain, bool) or not (
            isinstance(disturbance_gain, (int, float)) and 0.0 <= disturbance_gain <= 1.0
        ):
            raise ValueError(f"disturbance_gain must lie in [0, 1], got {disturbance_gain!r}")
        self.disturbance_gain = float(disturbance_gain)
        self.w_angle, self.w_rate, self.w_switch = float(w_angle), float(w_rate), float(w_switch)
        self.knee_gain = knee_gain
        self.ext_torque_model = ext_torque_model
        self.no_sensor_ext_torque = no_sensor_ext_torque
        self.switch_cost_moves = switch_cost_moves
        self.de_population, self.de_mutation = int(de_population), float(de_mutation)
        self.de_crossover, self.de_iterations = float(de_crossover), int(de_iterations)
        self._ready = False

    def reset(self, seed: int | None, description: EnvDescription) -> None:
        d = description
        if d.preview_steps < self.horizon:
            raise ValueError(
                f"{self.name}: horizon {self.horizon} needs the environment's preview_steps >= {self.horizon} "
                f"(got {d.preview_steps})"
            )
        self._ix = observation_layout(d, self.horizon)
        Q = np.zeros(Q_SIZE)
        Q[Q_W1], Q[Q_W2], Q[Q_W3], Q[Q_TS], Q[Q_NH] = self.w_angle, self.w_rate, self.w_switch, d.dt, self.horizon
        Q[Q_GAIN] = self.knee_gain if self.knee_gain is not None else 0.0
        Q[Q_BETA] = d.leg.knee_friction_nms
        Q[Q_NOSENSOR] = NO_SENSOR_MODES.index(self.no_sensor_ext_torque)
        Q[Q_HOLD] = EXT_TORQUE_MODELS.index(self.ext_torque_model)
        Q[Q_OPT] = OPTIMIZERS.index(self.optimizer)
        Q[Q_ALLMOVES] = SWITCH_COST_MOVES.index(self.switch_cost_moves)
        Q[Q_NP], Q[Q_F] = self.de_population, self.de_mutation
        Q[Q_CR], Q[Q_ITER] = self.de_crossover, self.de_iterations
        self._Q = Q
        self._model = model_arrays(d)
        n = len(self._model.forces)
        self._work = np.zeros(2 * n + 2 * self.horizon + 4)
        self._switch = np.zeros((n, n))
        self._warm = np.zeros(self.horizon, dtype=np.int64)
        self._best = np.zeros(self.horizon, dtype=np.int64)
        self._started = np.zeros(1, dtype=np.int64)
        seed_u64 = np.random.SeedSequence(seed).generate_state(1, dtype=np.uint64)
        self._rng = np.array([seed_u64[0] | np.uint64(1)], dtype=np.uint64)  # xorshift state must be non-zero
        self.last_cost = math.nan
        self._prev_rate: float | None = None
        self._prev_model_acc = 0.0
        self._ready = True

    @property
    def last_sequence(self) -> np.ndarray:
        """The level sequence (s_0 … s_{NH-1}) of the last decision."""
        return self._best.copy()

    def act(self, obs: np.ndarray) -> np.ndarray:
        if not self._ready:
            raise RuntimeError(f"{self.name}: call reset(seed, description) before act()")
        gain = self.disturbance_gain
        if gain > 0.0:
            # offset-free prediction: the acceleration the model missed last period, low-passed
            rate = float(obs[self._ix[OB_RATE]])
            if self._prev_rate is not None:
                missed = (rate - self._prev_rate) / self._Q[Q_TS] - self._prev_model_acc
                self._Q[Q_DIST] += gain * (missed - self._Q[Q_DIST])
            self._prev_rate = rate
        self.last_cost = mpc_step(
            obs,
            self._ix,
            self._Q,
            *self._model,
            self._work,
            self._switch,
            self._warm,
            self._rng,
            self._best,
            self._started,
        )
        if gain > 0.0:
            self._prev_model_acc = self._work[self._best[0]] - self._Q[Q_DIST]
        return self._model.commands[self._best[0]].copy()
