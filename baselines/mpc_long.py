"""Long-horizon finite-control-set MPC with gait preview and an exact search (``mpc-long``).

What it knows. Only the environment's description (:class:`exo_env.env.EnvDescription`): the
nominal gait, leg, contact model, hydraulics and transmission, the force levels, the sensors
and their noise; and one observation per step. From the nominal model it tabulates the plant
linearised along the reference (:mod:`exo_env.plant.period_model`): in error coordinates
e = φ2 - φ2*, ė = φ̇2 - φ̇2*, per control period starting at any time of the cycle,

    x(k+1) = Φ_k x(k) + a_k F_old + b_k F_new + c_k + g_k d,     x = (e, ė),

the exact discretisation of J(t) ë + D(t) ė + K(t) e = r(t) F - M_req(t) + d, with the ground
reaction's stiffness K and damping D along the gait, the transmission ratio r, the torque M_req
that tracks exactly and an offset-free disturbance d. The time in the cycle comes from the
observed phase (``phase_sin``, ``phase_cos``).

Each decision (one compiled call, ``mpc_long_step``):

1. **Estimator** (``estimator``; ``"auto"`` picks as below) —
   ``"kalman-d"``, the augmented filter (:mod:`exo_env.plant.nominal_estimator`, which runs this
   stage for any controller), under large rate noise (> 0.05 rad/s)
   and without the torque sensor: the disturbance estimated jointly with the tracking error, at
   every noise level. Its state is z = (e, ė, d_r, d_a, δ_T, δ_A), the disturbance of the model
   d = d_r + d_a + s_T(t) δ_T + s_A(t) δ_A:

   * δ_T, δ_A [m]: how far the toe's and the ankle's ground anchors lie from the reference's.
     The contact's horizontal springs are anchored where each point touches down, so a shank
     error at touch-down leaves a torque ≈ K e_td through the stance that the linear model
     (anchored as in perfect tracking) lacks; s(t) = ∂M_ext/∂x_anchor [N·m/m] and the anchor's
     shift per radian of shank error at touch-down c [m/rad] are tabulated from the nominal
     contact model (:mod:`exo_env.plant.period_model`, ``P_S_*``, ``P_C_*``). At a touch-down of
     the reference δ⁺ = c (e + τ ė) (τ: from the period's start to the touch-down), else a random
     walk of 1e-5 m per period.
   * d_r [N·m]: the rest of the external torque's model error (seen by the torque sensor), a
     random walk of σ_r = 0.1 N·m per period; a torque innovation beyond 2.5 standard deviations
     is taken as a jump of d_r (its variance raised until the innovation is 1σ: a contact event
     whose timing differs from the reference's), not as an angle error through K.
   * d_a [N·m]: the actuator's force error (not seen by the sensor), a random walk of
     σ_a = 0.15 N·m per period; without the sensor d_r is held at 0 and d_a, observable through
     the dynamics, is the integral action (Pannocchia & Rawlings 2003).

   Prediction over the period just ended: ė⁺ = Φ10 e + Φ11 ė + a1 F_old + b1 F_new + c1 + g1 d,
   the angle its trapezoidal integral e⁺ = e + Ts/2 (ė + ė⁺), with the estimator's period model
   (valve dead time and half the ramp modelled), F_old and F_new the levels of the observed
   valve commands (so a level applied instead of the chosen one is read, not assumed) less
   the valves' pressure-drop loss at the reference piston rate (``valve_loss_table``: it takes
   the one-period rate error from the true state from 0.09 to 0.06 rad/s in the periods that hold
   the level, from 0.21 to 0.09 in those that switch); rate process noise 0.05 rad/s per period
   (that error where the level is held) and the angle's as for ``"kalman"``. Measurements:
   e_m, ė_m with the description's noise variances plus the floors, and with the torque sensor
   M_ext,meas = M_ext*(t) - K(t) e - D(t) ė + d_r + s_T δ_T + s_A δ_A, variance σ_M²
   (description) + (0.1 N·m)². Started on the reference
   (z = 0, d_r's prior 100 N·m, d_a's 5 N·m, an anchor already down 1 mm). Tuning:
   docs/RESULTS.md, "The augmented filter".

   ``"rate"`` (small rate noise with the torque sensor) — a scalar filter that integrates the
   measured rate error and corrects with the measured angle error. ``"kalman"`` — a two-state
   Kalman filter over (e, ė), predicted with the same model and the force level that was applied,
   corrected with the measured angle and rate (noise variances from the description, plus a
   floor), started on the reference (x = 0) at the first step. Process noise per period:
   independent, of standard deviations ``angle_process_std_rad`` and ``rate_process_std_rad_s``
   (the model's error, mostly in the acceleration). ``estimator="none"`` uses the raw
   measurements instead.
2. **Disturbance** — ``"kalman-d"``: its d, the anchors' share following s(t) over the horizon
   and d_r + d_a held (times ``disturbance_decay`` per period). The other estimators, with a
   torque sensor: d = M_ext,meas - M_ext*(t) + K ê + D ê̇ (the measured external torque minus
   what the linear model predicts for the estimated error), low-passed with
   ``disturbance_gain`` and held over the horizon; without a sensor d = 0 and the preview table
   alone carries the ground reaction.
3. **Cost** — Σ_{n=1..NH} W1 e_n² + W2 ė_n² + Σ_{n=0..NH-1} [W3 E_sh(s_{n-1} → s_n) + W_fill
   E_fill(s_{n-1} → s_n) + W4 E_n(s_n)], E_sh from Eq. 4.17 with the chamber volumes at the
   measured knee angle (every move is charged), E_fill = Σ_i V_i p_new,i Δp_i / β0 over the
   chambers switched to a higher rail (the supply energy that fills them), E_n(s) the supply
   energy level s draws over period n along the reference motion (W4 = 0 by default).
4. **Search** — exact over all N_F^NH level sequences by sphere decoding
   (:mod:`baselines.sphere_decoder`), warm-started with the previous solution shifted; with
   ``node_cap`` reached it returns the best sequence found (never worse than the shifted one).

Weights (W1 per deg², W2 per (rad/s)², W3 per J, W_fill per J) and horizon: W = (2, 3, 7)
and W_fill = 7 (the supply energy that fills a chamber switched to a higher rail) at NH = 8,
chosen on the gait library's validation walkers by a rule fixed before the run (the lowest angle
error with the energy and switches within 5 % of the former defaults', which were W = (1.5, 3,
9.5), W_fill = 5 at NH = 10, tuned on the shipped gait): docs/RESULTS.md ("Long-horizon MPC",
"Chosen again on the validation walkers"; ``python -m tools.studies.mpc_long_validation``).
Valve dead time: modelled as the previous level acting for ``dead_time_s`` of each period; 0 (not
modelled) tracks best. ``force_lag``
models the force's whole response to a switch instead, from the nominal hydraulics
(:mod:`baselines.mpc_long_lag`): a dead time τ_d = τ_v + T_ramp/2 and a first-order lag τ_f
(the chambers' compression), the actuator force an extra state of the continuous prediction.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from baselines.base import check_choices
from baselines.fsa import chamber_volumes_at_knee, model_arrays
from baselines.mpc_long_lag import ForceLag, derive_force_lag
from baselines.sphere_decoder import prediction_qp, relaxed_optimum, reverse_cholesky, sphere_decode
from exo_env.env import EnvDescription
from exo_env.plant.nominal_estimator import (
    AUTO_RATE_STD_LIMIT,
    EST_KALMAN_D,
    ESTIMATORS,
    KF_DA,
    KF_DAN,
    KF_DR,
    KF_DT,
    OB_KNEE,
    Q_EST,
    Q_ESTIMATOR_SIZE,
    Q_M,
    X_D,
    X_E,
    X_ESTIMATOR_SIZE,
    X_FAPPLIED,
    X_FOLD,
    X_KF,
    X_KPREV,
    X_STARTED,
    configure,
    estimate,
    estimator_lag_s,
    estimator_settings_of,
    interp_at,
    interp_row,
    observation_layout,
    set_estimator_settings,
)
from exo_env.plant.period_model import (
    P_PSI,
    P_S_A,
    P_S_T,
    P_ZRATE,
    T_A,
    T_B,
    T_C,
    T_G,
    T_PHI,
    T_SIZE,
    PreviewTables,
    build_preview_tables,
    valve_loss_forces,
    valve_loss_table,
)

# noise-aware setting where the rate noise exceeds AUTO_RATE_STD_LIMIT (tuned on large-noise,
# seeds 0-5): W2 [1/(rad/s)²], W3 [1/J] and W_fill [1/J] (charging the fill energy there cost
# angle error: 1.12° against 1.09°); the filter's angle process noise: NOISY_ANGLE_PROCESS_STD
NOISY_W_RATE, NOISY_W_SWITCH, NOISY_W_FILL = 8.0, 18.0, 0.0
DEG2_PER_RAD2 = (180.0 / math.pi) ** 2
MAX_HORIZON = 20

# parameter array Q: the estimator's entries (exo_env.plant.nominal_estimator, Q_ESTIMATOR_SIZE),
# then the MPC's: weights W1 [1/rad²], W2, W3, the horizon NH, the node cap, β0 [Pa], W4, the
# tank pressure [Pa], the valves' loss in the prediction (0/1), W_fill, W_n, the decay of d
Q_W1, Q_W2, Q_W3, Q_NH, Q_CAP, Q_BETA0, Q_W4, Q_PTANK, Q_VLOSS, Q_WFILL, Q_WCOUNT, Q_DDECAY = range(
    Q_ESTIMATOR_SIZE, Q_ESTIMATOR_SIZE + 12
)
Q_SIZE = Q_ESTIMATOR_SIZE + 12
# controller state array X: the estimator's (X_ESTIMATOR_SIZE entries), then the search's nodes,
# cost and whether capped, F_{-1} of the last decision's prediction, and Σ_n min_s W4 E_n(s) (the
# level costs' constant, in the reported cost)
X_NODES, X_COST, X_CAPPED, X_FQP, X_LEVC = range(X_ESTIMATOR_SIZE, X_ESTIMATOR_SIZE + 5)
X_SIZE = X_ESTIMATOR_SIZE + 5


def _layout(description: EnvDescription) -> np.ndarray:
    return observation_layout(description, "mpc-long")


@numba.njit(cache=True)
def mpc_long_step(
    obs: np.ndarray,
    ix: np.ndarray,
    Q: np.ndarray,
    X: np.ndarray,
    points: np.ndarray,
    steps: np.ndarray,
    est_steps: np.ndarray,
    forces: np.ndarray,
    p_lev: np.ndarray,
    level_of_code: np.ndarray,
    n_rails: int,
    T: np.ndarray,
    Hh: np.ndarray,
    prev_seq: np.ndarray,
    best_seq: np.ndarray,
    model: np.ndarray,
    x0: np.ndarray,
    lev_cost: np.ndarray,
    f_eff: np.ndarray,
    f_sorted: np.ndarray,
    l_sorted: np.ndarray,
    v_loss: np.ndarray,
) -> int:
    """One decision; returns the level to apply (``best_seq[0]``). ``X`` is the controller's
    state (``X_*``, updated), ``prev_seq`` the previous solution (updated), ``model`` (NH ×
    T_SIZE) receives the period models used (d folded into c), ``x0`` the estimated (e, ė),
    ``lev_cost`` (NH × N_F) the per-step level costs c_n(s) of the supply energy."""
    nh = best_seq.shape[0]
    m = int(Q[Q_M])
    est_kind = int(Q[Q_EST] + 0.5)
    # 1.-2. the estimator (exo_env.plant.nominal_estimator): x0 = (ê, ê̇), d̂, the grid position,
    # the previous level; and its model of the period now starting, for the next estimate
    j, fr, k_prev, d = estimate(obs, ix, Q, X, points, est_steps, forces, level_of_code, n_rails, v_loss, x0)
    # 3. period models along the horizon (d folded into the affine term)
    Phi = np.empty((nh, 4))
    av = np.empty((nh, 2))
    bv = np.empty((nh, 2))
    wv = np.empty((nh, 2))
    d_n = d
    if est_kind == EST_KALMAN_D:  # the anchors' share follows their sensitivities instead
        d_n = X[X_KF + KF_DR] + X[X_KF + KF_DA]
    for n in range(nh):
        interp_row(steps, j + n * m, fr, model[n])
        row = model[n]
        d_period = d_n
        if est_kind == EST_KALMAN_D:  # the anchored contact's torque at the period's middle
            jm = j + n * m + m // 2
            d_period += interp_at(points, jm, fr, P_S_T) * X[X_KF + KF_DT]
            d_period += interp_at(points, jm, fr, P_S_A) * X[X_KF + KF_DAN]
        for q in range(4):
            Phi[n, q] = row[T_PHI + q]
        for q in range(2):
            av[n, q] = row[T_A + q]
            bv[n, q] = row[T_B + q]
            row[T_C + q] += row[T_G + q] * d_period
            wv[n, q] = row[T_C + q]
        d_n *= Q[Q_DDECAY]  # the disturbance model: d decays by this factor per period
    # forces of every level in every period: steady state less the valves' pressure-drop loss at
    # the reference piston rate (mid-period), sorted per period for the search
    n_lev = forces.shape[0]
    for n in range(nh):
        jm = j + n * m + m // 2
        z_rate = (1.0 - fr) * points[jm, P_ZRATE] + fr * points[jm + 1, P_ZRATE]
        if Q[Q_VLOSS] > 0.5:
            valve_loss_forces(z_rate, p_lev, Hh, f_eff[n])
        else:
            for s in range(n_lev):
                f_eff[n, s] = 0.0
        for s in range(n_lev):
            f_eff[n, s] += forces[s]
        order = np.argsort(f_eff[n])
        for q in range(n_lev):
            f_sorted[n, q] = f_eff[n, order[q]]
            l_sorted[n, q] = order[q]
    # 4. tracking cost as a quadratic in the forces, its factor and relaxed optimum
    Hq = np.empty((nh, nh))
    fq = np.empty(nh)
    X[X_FQP] = f_eff[0, k_prev]  # F_{-1}: the level applied now, its force in the coming period
    c0 = prediction_qp(Phi, av, bv, wv, x0, X[X_FQP], Q[Q_W1], Q[Q_W2], Hq, fq)
    L = np.empty((nh, nh))
    if not reverse_cholesky(Hq, L):
        ridge = 1e-12 * (abs(Hq[0, 0]) + 1e-300)
        for i in range(nh):
            Hq[i, i] += ridge
        reverse_cholesky(Hq, L)
    Fu = np.empty(nh)
    relaxed_optimum(L, fq, Fu)
    for i in range(nh):
        c0 += fq[i] * Fu[i]  # c0 = c - F_uᵀ H F_u = c + fᵀ F_u
    # switching weights W3 V_i / (2 β0) at the measured knee angle
    vol = np.empty(4)
    chamber_volumes_at_knee(obs[ix[OB_KNEE]], T, Hh, vol)
    sw_w = np.zeros((3, 4))
    for i in range(4):
        sw_w[0, i] = Q[Q_W3] * 0.5 * vol[i] / Q[Q_BETA0]
        sw_w[1, i] = (Q[Q_W4] + Q[Q_WFILL]) * vol[i] / Q[Q_BETA0]
    sw_w[2, 0] = Q[Q_WCOUNT]  # per move, whatever its pressure steps
    # supply energy of each level over each period along the reference motion: Σ_i (p_i - p_tank) ΔV_i,
    # charged W4 times, less the cheapest level's (the constant goes to c0, the rest is >= 0)
    w4 = Q[Q_W4]
    X[X_LEVC] = 0.0
    vol_a = np.empty(4)
    vol_b = np.empty(4)
    for n in range(nh):
        if w4 <= 0.0:
            for s in range(n_lev):
                lev_cost[n, s] = 0.0
            continue
        ja = j + n * m
        chamber_volumes_at_knee((1.0 - fr) * points[ja, P_PSI] + fr * points[ja + 1, P_PSI], T, Hh, vol_a)
        chamber_volumes_at_knee((1.0 - fr) * points[ja + m, P_PSI] + fr * points[ja + m + 1, P_PSI], T, Hh, vol_b)
        lo = np.inf
        for s in range(n_lev):
            e = 0.0
            for i in range(4):
                e += (p_lev[s, i] - Q[Q_PTANK]) * (vol_b[i] - vol_a[i])
            lev_cost[n, s] = w4 * e
            lo = min(lo, w4 * e)
        for s in range(n_lev):
            lev_cost[n, s] -= lo
        c0 += lo
        X[X_LEVC] += lo
    # 5. exact search from the shifted previous solution
    guess = np.empty(nh, dtype=np.int64)
    if X[X_STARTED] < 0.5:
        for i in range(nh):
            guess[i] = k_prev
    else:
        for i in range(nh - 1):
            guess[i] = prev_seq[i + 1]
        guess[nh - 1] = prev_seq[nh - 1]
    cap = int(Q[Q_CAP])
    value, nodes = sphere_decode(L, Fu, f_eff, f_sorted, l_sorted, p_lev, sw_w, k_prev, lev_cost, guess, cap, best_seq)
    for i in range(nh):
        prev_seq[i] = best_seq[i]
    # the filter's forces at the next decision: F_old of the period now starting, F_new its level's
    X[X_FOLD] = X[X_FAPPLIED] if X[X_STARTED] > 0.5 else X[X_FQP]
    X[X_FAPPLIED] = f_eff[0, best_seq[0]]
    X[X_NODES] = nodes
    X[X_COST] = value + c0
    X[X_CAPPED] = 1.0 if nodes >= cap else 0.0
    X[X_STARTED] = 1.0
    return best_seq[0]


class MPCLongController:
    """Long-horizon FCS-MPC with gait preview, offset-free disturbance, Kalman filter, exact search.

    Parameters (units):
        horizon: NH [control periods], 1 … 20 (default 8).
        w_angle: W1 per degree² of angle error (2). w_rate: W2 per (rad/s)² of rate error (3).
        w_switch: W3 per J of switching loss E_sh, every move of the sequence (7).
        w_energy: W4 per J of supply energy: each level's Σ_i (p_i - p_tank) ΔV_i over each period
            along the reference motion (energy drawn from every rail above the tank; recuperation
            counts negative), the cheapest level's subtracted (a constant per step).
        w_fill: weight per J of the supply energy that fills a chamber switched to a higher rail,
            V_i p_new Δp / β0 (charged with every such move; W4 charges it as well; 7).
        w_move: W_n, a constant cost per change of level (in the cost's units: 1 = a 1° error at
            the end of one period at W1 = 1 per deg²), whatever its pressure steps; with 3 rails
            neighbouring levels differ by half a rail step, so E_sh alone hardly prices a move (0).
        dead_time_s: valve dead time modelled in the prediction [s] (0: not modelled).
        force_lag: model the force's response to a switch (``mpc_long_lag.derive_force_lag`` of the
            description's nominal hydraulics: dead time τ_v + T_ramp/2, then a first-order lag of
            the chambers' compression; 2.5 ms and 0.42 ms with the shipped configuration) in the
            prediction and in the two-state filter, instead of ``dead_time_s`` (which must then
            be 0). The tables' grid is then at most 0.5 ms, and the part of the dead time below
            one grid interval goes to the lag, which keeps the response's first moment.
        node_cap: nodes per search before the best sequence so far is returned (> 0).
        use_ext_torque: use the torque sensor (when there is one) for the disturbance d; ``"auto"``
            (default): always with ``"kalman-d"``; with the other estimators unless the angle noise
            exceeds 0.02 rad (1σ), where d = M_ext,meas - M_ext* + K ê + D ê̇ would carry K times
            the estimate's error (≈ 20 N·m in stance).
        disturbance_gain: low-pass gain of d per period, (0, 1] (1: the latest estimate; not
            used by ``"kalman-d"``, whose d is filtered already).
        disturbance_decay: d is predicted to decay by this factor per period over the horizon,
            [0, 1] (1: held; the ground reaction's part of d vanishes at toe-off; ``"kalman-d"``:
            d_r + d_a only, its anchors' share follows their sensitivities).
        estimator: ``"kalman-d"`` (the augmented filter above), ``"kalman"`` (two-state filter
            over e, ė with the prediction model), ``"rate"`` (scalar filter: the measured rate
            integrated, corrected with the measured angle) or ``"none"`` (raw measurements);
            ``"auto"`` (default): ``"rate"`` when the rate noise is at most 0.05 rad/s (1σ) and
            there is a torque sensor, else ``"kalman-d"``.
        angle_process_std_rad, rate_process_std_rad_s: process noise of the filter per period
            [rad, rad/s]; the rate's default (None): 0.1 for ``"kalman"``, 0.05 for ``"kalman-d"``.
        grid_s: grid of the preview tables [s] (the control period is cut into whole steps).
        noise_aware: where the description's rate noise exceeds 0.05 rad/s (1σ), use W2 = 8,
            W3 = 18, W_fill = 0 and an angle process noise of 1e-3 rad instead of the given values (the
            measured rate is then too poor to be weighted like the nominal one; see
            docs/RESULTS.md).
        valve_loss: model the force the valves' pressure drops take off each level at the
            reference piston rate (``exo_env.plant.period_model.valve_loss_forces``) in the prediction.
        The augmented filter's (``"kalman-d"``; per control period, 1σ):
        disturbance_process_std_nm: random walk of d_r [N·m] (0.1).
        actuator_disturbance_std_nm: random walk of d_a [N·m] (0.15).
        anchor_process_std_m: random walk of an anchor on the ground [m] (1e-5).
        anchor_touchdown_std_m: an anchor's spread about c (e + τ ė) at touch-down [m] (1e-3).
        torque_noise_floor_nm: added to the torque sensor's noise [N·m] (0.1; the description's
            is 0 in every scenario, and the linear measurement model is not exact).
        estimator_valve_loss: the valves' pressure-drop loss in the filter's forces (True).
        disturbance_jump_gate: the torque innovation [standard deviations] beyond which it is a
            jump of d_r (2.5; 0: no gate).
    """

    def __init__(
        self,
        horizon: int = 8,
        w_angle: float = 2.0,
        w_rate: float = 3.0,
        w_switch: float = 7.0,
        w_energy: float = 0.0,
        w_fill: float = 7.0,
        w_move: float = 0.0,
        dead_time_s: float = 0.0,
        force_lag: bool = False,
        node_cap: int = 3000,
        use_ext_torque: bool | str = "auto",
        disturbance_gain: float = 1.0,
        disturbance_decay: float = 1.0,
        estimator: str = "auto",
        angle_process_std_rad: float = 3e-4,
        rate_process_std_rad_s: float | None = None,
        grid_s: float = 1e-3,
        valve_loss: bool = False,
        noise_aware: bool = True,
        disturbance_process_std_nm: float = 0.1,
        actuator_disturbance_std_nm: float = 0.15,
        anchor_process_std_m: float = 1e-5,
        anchor_touchdown_std_m: float = 1e-3,
        torque_noise_floor_nm: float = 0.1,
        estimator_valve_loss: bool = True,
        disturbance_jump_gate: float = 2.5,
    ) -> None:
        check_choices(estimator=(estimator, ESTIMATORS + ("auto",)))
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or not 1 <= horizon <= MAX_HORIZON:
            raise ValueError(f"horizon must be an integer in [1, {MAX_HORIZON}], got {horizon!r}")
        for name, v in (
            ("w_angle", w_angle),
            ("w_rate", w_rate),
            ("w_switch", w_switch),
            ("w_energy", w_energy),
            ("w_fill", w_fill),
            ("w_move", w_move),
            ("dead_time_s", dead_time_s),
        ):
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if not isinstance(force_lag, (bool, np.bool_)):
            raise ValueError(f"force_lag must be True or False, got {force_lag!r}")
        if force_lag and dead_time_s > 0:
            raise ValueError("dead_time_s must be 0 with force_lag (the force lag models the dead time itself)")
        if w_angle + w_rate <= 0:
            raise ValueError("w_angle and w_rate must not both be 0")
        if isinstance(node_cap, bool) or not isinstance(node_cap, (int, np.integer)) or node_cap < 1:
            raise ValueError(f"node_cap must be an integer >= 1, got {node_cap!r}")
        if isinstance(disturbance_decay, bool) or not (
            isinstance(disturbance_decay, (int, float)) and 0.0 <= disturbance_decay <= 1.0
        ):
            raise ValueError(f"disturbance_decay must lie in [0, 1], got {disturbance_decay!r}")
        self.name = "mpc-long"
        self.horizon = int(horizon)
        self.required_preview_steps = 0  # the preview comes from the gait in the description
        self.w_angle, self.w_rate, self.w_switch = float(w_angle), float(w_rate), float(w_switch)
        self.w_energy = float(w_energy)
        self.w_fill = float(w_fill)
        self.w_move = float(w_move)
        self.dead_time_s = float(dead_time_s)
        self.force_lag = bool(force_lag)
        self.active_force_lag: ForceLag | None = None
        self.node_cap = int(node_cap)
        self.disturbance_decay = float(disturbance_decay)
        self.estimator = estimator
        # the estimator's (exo_env.plant.nominal_estimator: checked and set there)
        set_estimator_settings(self, **estimator_settings_of(locals()))
        if not isinstance(valve_loss, (bool, np.bool_)):
            raise ValueError(f"valve_loss must be True or False, got {valve_loss!r}")
        self.valve_loss = bool(valve_loss)
        self._tables_key: tuple | None = None
        self._v_loss_key: tuple | None = None
        self._v_loss = np.zeros((1, 1))
        self._ready = False

    def reset(self, seed: int | None, description: EnvDescription) -> None:
        d = description
        self._ix = _layout(d)
        key = (id(d.gait), id(d.leg), id(d.contact), d.grf, id(d.transmission), id(d.hydraulics), d.dt)
        if self._tables_key != key:  # the tables depend on the nominal model only
            if self.force_lag:
                grid, dead, tau = self._lag_grid(d)
                self.tables: PreviewTables = build_preview_tables(d, self.horizon, grid, dead, tau)
                self.estimator_tables = build_preview_tables(d, 1, grid, dead, tau)
            else:
                self.tables = build_preview_tables(d, self.horizon, self.grid_s, self.dead_time_s)
                self.estimator_tables = build_preview_tables(d, 1, self.grid_s, estimator_lag_s(d))
            self._tables_key = key
        tb = self.tables
        (_, self._T, self._H, self._forces, commands, rails, beta0, self._n_rails, self._level_of_code) = model_arrays(
            d
        )
        self._commands = commands
        self._p_lev = np.ascontiguousarray(rails[commands], dtype=np.float64)  # rail pressure per level, chamber
        Q = np.zeros(Q_SIZE)
        Q[Q_W1], Q[Q_W2], Q[Q_W3] = self.w_angle * DEG2_PER_RAD2, self.w_rate, self.w_switch
        noisy = self.noise_aware and d.noise.rate_std_rad_s > AUTO_RATE_STD_LIMIT
        if noisy:
            Q[Q_W2], Q[Q_W3] = NOISY_W_RATE, NOISY_W_SWITCH
        Q[Q_NH], Q[Q_CAP] = self.horizon, self.node_cap
        # the estimator's entries (exo_env.plant.nominal_estimator.configure), then the MPC's
        estimator, use_d = configure(Q, d, tb, self)
        self.active_estimator, self.active_use_ext_torque = estimator, use_d
        Q[Q_DDECAY] = self.disturbance_decay
        Q[Q_BETA0] = beta0
        Q[Q_W4], Q[Q_PTANK] = self.w_energy, float(rails[0])
        Q[Q_VLOSS] = 1.0 if self.valve_loss else 0.0
        Q[Q_WFILL] = NOISY_W_FILL if noisy else self.w_fill
        Q[Q_WCOUNT] = self.w_move
        self._Q = Q
        self._X = np.zeros(X_SIZE)
        self._prev = np.zeros(self.horizon, dtype=np.int64)
        self._best = np.zeros(self.horizon, dtype=np.int64)
        self._model = np.zeros((self.horizon, T_SIZE))
        self._x0 = np.zeros(2)
        self._lev_cost = np.zeros((self.horizon, len(self._forces)))
        self._f_eff = np.zeros((self.horizon, len(self._forces)))
        self._f_sorted = np.zeros((self.horizon, len(self._forces)))
        self._l_sorted = np.zeros((self.horizon, len(self._forces)), dtype=np.int64)
        if estimator == "kalman-d" and self.estimator_valve_loss:  # the nominal model's, once per model
            vkey = (key, id(d.force_levels), d.n_rails)
            if self._v_loss_key != vkey:
                self._v_loss = valve_loss_table(tb.points, self._p_lev, self._H)
                self._v_loss_key = vkey
        else:
            self._v_loss, self._v_loss_key = np.zeros((1, 1)), None
        self._ready = True

    def _lag_grid(self, d: EnvDescription) -> tuple[float, float, float]:
        """(grid [s], dead time on the grid [s], lag [s]) of the force-lag model: the grid at most
        0.5 ms and dividing the period, the dead time rounded down to it, the remainder added to
        the lag (the response's first moment τ_d + τ_f is kept)."""
        lag = derive_force_lag(d.hydraulics)
        self.active_force_lag = lag
        m = max(1, round(d.dt / min(self.grid_s, 0.5e-3)))
        h = d.dt / m
        dead = min(math.floor(lag.dead_s / h + 1e-9), m - 1) * h
        return h, dead, lag.tau_s + (lag.dead_s - dead)

    # --- diagnostics of the last decision --------------------------------------------------
    @property
    def last_sequence(self) -> np.ndarray:
        """The level sequence (s_0 … s_{NH-1}) of the last decision."""
        return self._best.copy()

    @property
    def last_nodes(self) -> int:
        """Nodes the last search evaluated."""
        return int(self._X[X_NODES])

    @property
    def last_estimate(self) -> np.ndarray:
        """The estimated error state (e [rad], ė [rad/s]) of the last decision."""
        return self._x0.copy()

    @property
    def last_cost(self) -> float:
        return float(self._X[X_COST])

    @property
    def last_disturbance_nm(self) -> float:
        return float(self._X[X_D])

    @property
    def diagnostics(self) -> dict[str, float]:
        """Recorded per step by the harness as ``ctrl_*``: search nodes, whether the node cap
        stopped the search, the disturbance estimate [N·m] and the estimated angle error [deg]."""
        X = self._X
        return {"nodes": X[X_NODES], "capped": X[X_CAPPED], "disturbance_nm": X[X_D], "e_est_deg": math.degrees(X[X_E])}

    def last_problem(self) -> dict:
        """The last decision's prediction problem: period models (``phi`` NH×4, ``a``, ``b``,
        ``w`` NH×2 with d folded into ``w``), the estimated state ``x0`` = (e, ė), the level
        applied before ``k_prev``, weights in 1/rad², 1/(rad/s)², the switching weights
        ``sw_w`` (W3 V_i / 2β0) and the level table; for tests and figures."""
        m = self._model
        return {
            "phi": m[:, T_PHI : T_PHI + 4].copy(),
            "a": m[:, T_A : T_A + 2].copy(),
            "b": m[:, T_B : T_B + 2].copy(),
            "w": m[:, T_C : T_C + 2].copy(),
            "x0": self._x0.copy(),
            "f_prev": float(self._X[X_FQP]),
            "w1": float(self._Q[Q_W1]),
            "w2": float(self._Q[Q_W2]),
            "forces": self._forces.copy(),
            "p_lev": self._p_lev.copy(),
            "forces_by_period": self._f_eff.copy(),
            "sequence": self._best.copy(),
            "cost": self.last_cost,
            "nodes": self.last_nodes,
            "k_prev": int(self._X[X_KPREV]),
            "lev_cost": self._lev_cost.copy(),
            "lev_const": float(self._X[X_LEVC]),
            "sw_w": self.last_switch_weights(),
        }

    def last_switch_weights(self) -> np.ndarray:
        """(W3 V_i / (2 β0), (W4 + W_fill) V_i / β0, (W_n, 0, 0, 0)) at the knee angle of the last observation
        (``switch_cost``; W_n per move)."""
        vol = np.empty(4)
        chamber_volumes_at_knee(float(self._last_obs[self._ix[OB_KNEE]]), self._T, self._H, vol)
        Q = self._Q
        const = np.array([Q[Q_WCOUNT], 0.0, 0.0, 0.0])
        return np.stack([Q[Q_W3] * 0.5 * vol / Q[Q_BETA0], (Q[Q_W4] + Q[Q_WFILL]) * vol / Q[Q_BETA0], const])

    def predicted_trajectory(self) -> np.ndarray:
        """(e, ė) at the ends of the NH periods predicted for the last decision's sequence."""
        p = self.last_problem()
        x = p["x0"].copy()
        out = np.empty((self.horizon, 2))
        f_old = p["f_prev"]
        for n in range(self.horizon):
            f_new = self._f_eff[n, self._best[n]]
            phi = p["phi"][n].reshape(2, 2)
            x = phi @ x + p["a"][n] * f_old + p["b"][n] * f_new + p["w"][n]
            out[n] = x
            f_old = f_new
        return out

    def set_applied_level(self, level: int) -> None:
        """Force level ``level`` (index into the description's force levels) was applied in the
        period the last decision started, instead of the level it chose (a demonstration
        collector executing a perturbed action, a safety override). The filter's next
        prediction then uses that level's force over the period; the previous valve command
        itself is read from the next observation as always (``"kalman-d"`` takes both forces
        of its prediction from the observed valve commands, so it needs no call)."""
        if not self._ready:
            raise RuntimeError(f"{self.name}: call reset(seed, description) before set_applied_level()")
        if not 0 <= int(level) < self._f_eff.shape[1]:
            raise ValueError(f"{self.name}: level must be in [0, {self._f_eff.shape[1] - 1}], got {level!r}")
        self._X[X_FAPPLIED] = self._f_eff[0, int(level)]

    def act(self, obs: np.ndarray) -> np.ndarray:
        if not self._ready:
            raise RuntimeError(f"{self.name}: call reset(seed, description) before act()")
        self._last_obs = obs
        level = mpc_long_step(
            obs,
            self._ix,
            self._Q,
            self._X,
            self.tables.points,
            self.tables.steps,
            self.estimator_tables.steps,
            self._forces,
            self._p_lev,
            self._level_of_code,
            self._n_rails,
            self._T,
            self._H,
            self._prev,
            self._best,
            self._model,
            self._x0,
            self._lev_cost,
            self._f_eff,
            self._f_sorted,
            self._l_sorted,
            self._v_loss,
        )
        return self._commands[level].copy()
