"""A learned controller with memory, trained by imitating ``mpc-long`` (DAgger): numpy inference.

What it sees, per control period k (nothing but what a real controller has: the observation,
the description's nominal information and its own past):

* the raw observation o_k (every entry, in the environment's order);
* five measured signals: the shank-angle tracking error e_φ2 = φ2,meas − φ2* [rad], the rate
  error e_φ̇2 = φ̇2,meas − φ̇2* [rad/s], the measured external torque M_ext,meas [N·m], the
  measured knee angle ψ [rad] and knee rate ψ̇ [rad/s];
* the **memory**: the differences s_k − s_{k−j} of those five signals to their values
  j control periods back (``lags``: ``MEMORY_LAGS`` = 1 … 6 by default, 1, 2, 3, 4, 6, 8, 12, 16
  in the shipped policy; before the episode's first periods the oldest value available stands
  in, so the differences start at 0);
* optionally (``filters``, time constants τ in control periods; 3, 10 and 30 in the shipped
  policy) **first-order low-passes** of the same five signals, m_k = m_{k−1} + α (s_k − m_{k−1}) with
  α = 1 − exp(−1/τ), started at the episode's first value: an average over the controller's own
  past measurements, as the expert's Kalman filter averages;
* optionally (``actuator_level_forces_n`` in ``policy.json``) a sixth signal with the same
  memory and low-passes: the nominal actuator torque F_level · dz1/dψ [N·m] of the level applied
  over the last period, the input history from which an observer would predict the motion;
* the one-hot of the two previously applied force levels (the level of the valve command in
  o_k, applied over period k − 1, and the one before it);
* the description's sensor noise (angle, rate and torque standard deviations): constant over an
  episode; the expert weighs its measurements by them, so the learner is told them too.

Entries are found by the environment's observation names, never by position. The features are
standardised with statistics frozen at the end of training's first round (``normalization.json``)
and fed to an MLP (ReLU hidden layers, float32, ``policy_weights.npz``, read with
``allow_pickle=False``) whose logits score the force levels (the description's order, sorted by
force). The decision is the argmax, optionally with **hysteresis** h [logits]: the level
applied in the previous period is kept unless another level's logit exceeds it by more than h;
and optionally with a **dwell** restraint (D periods, h_D logits): a level applied for D
periods or fewer since the switch to it is kept unless another wins by more than h_D (the
learner's excess switches over its expert's are switches back within a period or two).
The chosen level's valve command is the action.

* optionally (``"estimator"`` in ``policy.json``, its arrays in ``estimator_weights.npz``) a
  **learned estimator** of the tracking error (:mod:`agents.tracking_estimator`): a GRU over the
  observation, the signals and the noise levels, trained on the simulator's true error; its
  estimate (ê, ê̇) and its hidden state are features;
* optionally (``"nominal_estimator"`` in ``policy.json``: its settings) the policy's own
  **estimate on the nominal model**, ``mpc-long``'s estimator run by the controller
  (:class:`exo_env.plant.nominal_estimator.NominalEstimator`): ê [°], ê̇ [rad/s] and the
  disturbance d̂ [N·m] as the last three features (the shipped policy's).

A policy directory holds ``policy_weights.npz``, ``normalization.json`` and ``policy.json``
(observation names, environment options, force-level commands, memory lags, the low-passes'
time constants, with the actuator-torque signal its levels' forces, hidden layers, the
hysteresis chosen in training, the dwell restraint if one was chosen: ``dwell_periods``,
``dwell_hysteresis_logits``); ``tools/dagger/train.py`` writes them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numba
import numpy as np

from agents.mlp_policy import (
    WEIGHTS_FILE,
    Layers,
    check_trained_for,
    checked_layers,
    read_json_object,
    read_weights,
    write_layer_arrays,
)
from agents.tracking_estimator import ESTIMATOR_FILE, GruEstimator, gru_step
from agents.tracking_estimator import OUTPUTS as EST_OUTPUTS
from exo_env.plant.hydraulics import level_code_table
from exo_env.plant.nominal_estimator import PACKED_FORCES, PACKED_X0, NominalEstimator, estimate_packed

DEFAULT_POLICY_DIR = Path(__file__).resolve().parent / "policies" / "dagger"
POLICY_FILES = (WEIGHTS_FILE, "normalization.json", "policy.json")
MAX_DWELL_PERIODS = 50  # the dwell restraint's D: half a second of control periods at most
# the nominal-model estimate appended to the features (policy.json's ``nominal_estimator``: the
# settings of an exo_env.plant.nominal_estimator.NominalEstimator, {} for its defaults)
NOMINAL_ESTIMATE_NAMES = ("nominal_e_deg", "nominal_de_rad_s", "nominal_d_nm")


def nominal_estimate_features(estimator: NominalEstimator, obs: np.ndarray) -> np.ndarray:
    """The estimator's update at ``obs`` as features: (ê [°], ê̇ [rad/s], d̂ [N·m])."""
    e, de, d = estimator.update(obs)
    return np.array([np.degrees(e), de, d])


FORMAT_VERSION = 1
MEMORY_LAGS: tuple[int, ...] = (1, 2, 3, 4, 5, 6)  # control periods back (10 ms each by default)
# the measured signals whose recent changes the policy sees (feature-name stems)
SIGNALS: tuple[str, ...] = ("angle_error", "rate_error", "ext_torque", "knee_angle", "knee_rate")
# the optional sixth signal: the nominal actuator torque of the level applied over the last
# period, F_level · dz1/dψ [N·m] (the level's steady-state force [N] times the observed
# transmission ratio [m/rad]); its memory is the input history an observer integrates
ACTUATOR_SIGNAL = "actuator_torque"
N_PREVIOUS_LEVELS = 2
# the description's noise standard deviations (NoiseSpec fields) given as features
NOISE_FIELDS: tuple[str, ...] = ("angle_std_rad", "rate_std_rad_s", "torque_std_nm")
ACTIVATION = "relu"
VALVES = ("valve_a", "valve_b", "valve_c", "valve_d")


# ------------------------------------------------------------------------------ features
def feature_names(
    observation_names: Sequence[str],
    n_levels: int,
    lags: Sequence[int] = MEMORY_LAGS,
    filters: Sequence[float] = (),
    actuator_signal: bool = False,
    estimator_hidden: int | None = None,
) -> list[str]:
    """The names of the features :class:`FeatureBuilder` gives, in order (``estimator_hidden``:
    the learned estimator's hidden size, None without one)."""
    signals = (*SIGNALS, ACTUATOR_SIGNAL) if actuator_signal else SIGNALS
    names = [f"obs:{n}" for n in observation_names]
    names += list(signals)
    names += [f"d{j}:{s}" for j in lags for s in signals]
    names += [f"lp{tau:g}:{s}" for tau in filters for s in signals]
    names += [f"level_prev{m}:{k}" for m in range(1, N_PREVIOUS_LEVELS + 1) for k in range(n_levels)]
    names += [f"noise:{f}" for f in NOISE_FIELDS]
    if estimator_hidden is not None:
        names += [f"est:{o}" for o in EST_OUTPUTS] + [f"est_h:{k}" for k in range(estimator_hidden)]
    return names


class FeatureBuilder:
    """Features with memory from one observation per step and the builder's own past.

    ``observation_names``: the environment's (``description.observation_names``); it must hold
    the shank angle and rate and their references, ``ext_torque``, ``knee_angle``,
    ``knee_rate`` and ``valve_a`` … ``valve_d``. ``commands`` (n_levels, 4): the force levels'
    valve commands in the policy's level order; ``n_rails`` the rails per chamber; ``filters``
    the low-passes' time constants [control periods] (empty: none); ``level_forces_n``
    (n_levels; None: no sixth signal) the levels' nominal steady-state forces [N], for the
    actuator-torque signal (``ACTUATOR_SIGNAL``; the observation must then hold
    ``transmission_ratio``); ``estimator`` a learned estimator of the tracking error
    (:class:`agents.tracking_estimator.GruEstimator`; None: none), which reads the observation,
    the signals and the noise levels (``estimator_inputs``) and adds (ê, ê̇) and its hidden state.
    :meth:`reset` starts an episode (the memory cleared, the noise features set); each call of
    :meth:`features` takes the next observation and returns its feature vector (float64).
    """

    def __init__(
        self,
        observation_names: Sequence[str],
        commands: np.ndarray,
        n_rails: int,
        lags: Sequence[int] = MEMORY_LAGS,
        filters: Sequence[float] = (),
        level_forces_n: Sequence[float] | np.ndarray | None = None,
        estimator: GruEstimator | None = None,
    ) -> None:
        names = list(observation_names)
        need = ("shank_angle", "shank_angle_ref", "shank_rate", "shank_rate_ref", "ext_torque", "knee_angle")
        missing = [n for n in (*need, "knee_rate", *VALVES) if n not in names]
        if missing:
            raise ValueError(f"the observation lacks {missing} (has {names})")
        self.lags = tuple(int(j) for j in lags)
        if not self.lags or min(self.lags) < 1 or len(set(self.lags)) != len(self.lags):
            raise ValueError(f"memory lags must be distinct integers >= 1, got {lags!r}")
        self.filters = tuple(float(t) for t in filters)
        if any(not (np.isfinite(t) and t > 0) for t in self.filters) or len(set(self.filters)) != len(self.filters):
            raise ValueError(f"low-pass time constants must be distinct numbers > 0 [periods], got {filters!r}")
        self._alpha_vec = np.array([1.0 - np.exp(-1.0 / t) for t in self.filters])  # the low-passes' α
        ix = {n: i for i, n in enumerate(names)}
        self.actuator_signal = level_forces_n is not None
        self.level_forces_n = np.zeros(0) if level_forces_n is None else np.asarray(level_forces_n, dtype=np.float64)
        if self.actuator_signal:
            if "transmission_ratio" not in ix:
                raise ValueError(f"the actuator-torque signal needs the observation's transmission_ratio (has {names})")
            if self.level_forces_n.shape != (len(commands),) or not np.all(np.isfinite(self.level_forces_n)):
                raise ValueError(
                    f"level_forces_n must hold one finite force [N] per force level ({len(commands)}), "
                    f"got shape {self.level_forces_n.shape}"
                )
        self._i_ratio = ix.get("transmission_ratio", -1) if self.actuator_signal else -1
        self._i_angle, self._i_angle_ref = ix["shank_angle"], ix["shank_angle_ref"]
        self._i_rate, self._i_rate_ref = ix["shank_rate"], ix["shank_rate_ref"]
        self._i_direct = np.array([ix["ext_torque"], ix["knee_angle"], ix["knee_rate"]])
        self._i_valves = np.array([ix[v] for v in VALVES])
        self.commands = np.asarray(commands, dtype=np.int64)
        self.n_levels = len(self.commands)
        self.n_rails = int(n_rails)
        self._level_of_code = level_code_table(self.commands, self.n_rails)
        self._powers = self.n_rails ** np.arange(4, dtype=np.int64)  # command_codes' mixed radix
        self.n_obs = len(names)
        self.estimator = estimator
        est_hidden = estimator.n_hidden if estimator is not None else None
        self.names = feature_names(names, self.n_levels, self.lags, self.filters, self.actuator_signal, est_hidden)
        self.n_features = len(self.names)
        self.signal_names = (*SIGNALS, ACTUATOR_SIGNAL) if self.actuator_signal else SIGNALS
        n_sig = len(self.signal_names)
        self._hist = np.zeros((max(self.lags), n_sig))  # the last max(lags) periods' signals, a ring
        # the ring's rows j = lags periods back, for each position of the next row to write
        rows = [(p - np.array(self.lags)) % len(self._hist) for p in range(len(self._hist))]
        self._ring_rows_array = np.array(rows, dtype=np.int64)
        self._i_valves_list = [int(i) for i in self._i_valves]
        self._powers_list = [int(p) for p in self._powers]
        # slices of the feature vector
        self._o_sig = self.n_obs
        self._o_mem = self._o_sig + n_sig
        self._o_lp = self._o_mem + n_sig * len(self.lags)
        self._o_lev = self._o_lp + n_sig * len(self.filters)
        self._lp = np.zeros((len(self.filters), n_sig))  # the low-passes' states
        self._o_noise = self._o_lev + N_PREVIOUS_LEVELS * self.n_levels
        # what the compiled fill (_fill_features) reads
        self._i_signals = np.array(
            [ix[n] for n in ("shank_angle", "shank_angle_ref", "shank_rate", "shank_rate_ref")] + list(self._i_direct)
        )
        self._level_of_code = np.ascontiguousarray(self._level_of_code, dtype=np.int64)
        self._offsets = np.array(
            [self.n_obs, self._o_mem, self._o_lp, self._o_lev, self.n_levels, self._o_noise], dtype=np.int64
        )
        self._noise = np.zeros(len(NOISE_FIELDS))
        # the estimator's inputs: the observation and the signals (f[:o_mem]), then the noise levels
        self.estimator_inputs = self._o_mem + len(NOISE_FIELDS)
        self._o_est = self._o_noise + len(NOISE_FIELDS)
        if estimator is not None:
            if estimator.n_inputs != self.estimator_inputs:
                raise ValueError(
                    f"the estimator takes {estimator.n_inputs} inputs; these features give it {self.estimator_inputs}"
                )
            self._est_u = np.zeros(self.estimator_inputs)
            self._est_out = np.zeros(len(EST_OUTPUTS))
            self._est_arrays = estimator.compiled_arrays()
        # the memory's scalars, where the compiled steps read and update them: the ring's next
        # row to write (the oldest), started (0/1), the level before the last, the last level,
        # the periods the last level has been applied since the switch to it
        self._state = np.array(STATE_START, dtype=np.int64)

    @property
    def previous_level(self) -> int:
        """The level of the last observation's valve command (-1 before the episode's first)."""
        return int(self._state[STATE_PREVIOUS])

    @property
    def periods_held(self) -> int:
        """The periods the last observation's level has been applied since the switch to it
        (``NOT_SWITCHED`` for the episode's first level, which no switch chose)."""
        return int(self._state[STATE_HELD])

    def reset(self, noise: Any = None) -> None:
        """Start an episode: clear the memory; ``noise`` is the description's ``NoiseSpec`` (or
        None: zeros), its standard deviations the noise features."""
        # in place: compiled_arrays() hands out this array itself
        self._noise[:] = [float(getattr(noise, f, 0.0)) if noise is not None else 0.0 for f in NOISE_FIELDS]
        self._state[:] = STATE_START
        if self.estimator is not None:
            self.estimator.reset()

    @property
    def last_estimate(self) -> np.ndarray | None:
        """The learned estimator's (ê [rad], ê̇ [rad/s]) of the last observation (None without one)."""
        return self._est_out.copy() if self.estimator is not None else None

    def level_of(self, obs: np.ndarray) -> int:
        """The force level of the valve command in ``obs`` (the one applied over the last period)."""
        valves = [round(float(obs[i])) for i in self._i_valves_list]
        code = sum(v * p for v, p in zip(valves, self._powers_list))
        level = int(self._level_of_code[code]) if 0 <= code < len(self._level_of_code) else -1
        if level < 0 or min(valves) < 0 or max(valves) >= self.n_rails:
            raise ValueError(f"valve command {valves} in the observation is no force level")
        return level

    def signals(self, obs: np.ndarray) -> np.ndarray:
        """(e_φ2 [rad], e_φ̇2 [rad/s], M_ext,meas [N·m], ψ [rad], ψ̇ [rad/s]) of one observation,
        with the actuator torque F_level · dz1/dψ [N·m] sixth if the builder has that signal."""
        o = np.asarray(obs, dtype=np.float64)
        s = np.empty(len(self.signal_names))
        s[0] = o[self._i_angle] - o[self._i_angle_ref]
        s[1] = o[self._i_rate] - o[self._i_rate_ref]
        s[2:5] = o[self._i_direct]
        if self.actuator_signal:
            s[5] = self.level_forces_n[self.level_of(o)] * o[self._i_ratio]
        return s

    def features(self, obs: np.ndarray) -> np.ndarray:
        """The feature vector (float64, ``self.names``) of the episode's next observation."""
        o = np.asarray(obs, dtype=np.float64)
        f = np.empty(self.n_features)
        level = _features_step(o, f, *self.compiled_arrays())
        if level < 0:
            self.level_of(o)  # raises, naming the valve command
        est = self.estimator
        if est is not None:
            u, n = self._est_u, self._o_mem
            u[:n] = f[:n]
            u[n:] = self._noise
            gru_step(u, est.h, est._x, est._gates, self._est_out, *self._est_arrays)
            o_est = self._o_est
            f[o_est : o_est + len(EST_OUTPUTS)] = self._est_out
            f[o_est + len(EST_OUTPUTS) :] = est.h
        return f

    def compiled_arrays(self) -> tuple[Any, ...]:
        """What the compiled steps (:func:`_features_step`, :func:`_decide_step`) read after the
        observation and the feature vector, the memory's arrays among them (updated in place)."""
        return (
            self._i_signals,
            self._i_valves,
            self._powers,
            self._level_of_code,
            self._hist,
            self._ring_rows_array,
            self._lp,
            self._alpha_vec,
            self._state,
            self._offsets,
            self._noise,
            self.level_forces_n,
            self._i_ratio,
        )


STATE_POS, STATE_STARTED, STATE_BEFORE, STATE_PREVIOUS, STATE_HELD = range(5)  # FeatureBuilder._state
NOT_SWITCHED = 1 << 30  # STATE_HELD of the episode's first level: longer than any dwell
STATE_START = (0, 0, -1, -1, NOT_SWITCHED)


@numba.njit(cache=True, error_model="numpy", boundscheck=False)
def _features_step(
    o, f, i_sig, i_valves, powers, level_of_code, hist, ring_rows, lp, alpha, state, off, noise, level_forces, i_ratio
):  # pragma: no cover - compiled
    """One period of the memory: :func:`_fill_features` at the ring position and with the
    scalars of ``state``, which then moves on by one period; returns the level of ``o``'s valve
    command (-1: none, the memory unchanged)."""
    pos = state[STATE_POS]
    level = _fill_features(
        o,
        f,
        i_sig,
        i_valves,
        powers,
        level_of_code,
        hist,
        pos,
        ring_rows[pos],
        lp,
        alpha,
        state[STATE_STARTED] == 1,
        state[STATE_BEFORE],
        off,
        noise,
        level_forces,
        i_ratio,
    )
    if level < 0:
        return -1
    state[STATE_STARTED] = 1
    state[STATE_POS] = (pos + 1) % hist.shape[0]
    state[STATE_BEFORE] = level
    if state[STATE_PREVIOUS] >= 0 and state[STATE_PREVIOUS] != level:
        state[STATE_HELD] = 1  # switched: applied over one period so far
    elif state[STATE_HELD] < NOT_SWITCHED:
        state[STATE_HELD] += 1
    state[STATE_PREVIOUS] = level
    return level


@numba.njit(cache=True, error_model="numpy", boundscheck=False)
def _choose_level(q, level, hysteresis, held, dwell_periods, dwell_hysteresis):  # pragma: no cover - compiled
    """The argmax of the logits ``q`` (the first maximum, as numpy's); with a threshold > 0
    the previous ``level`` kept unless another wins by more (as :func:`hysteresis_choice`): h =
    ``hysteresis``, or ``dwell_hysteresis`` if larger while the level has been ``held`` for
    ``dwell_periods`` periods or fewer (:func:`restraint_threshold`)."""
    best = 0
    for k in range(1, q.shape[0]):
        if q[k] > q[best]:
            best = k
    h = hysteresis
    if held <= dwell_periods and dwell_hysteresis > h:
        h = dwell_hysteresis
    if h > 0.0 and best != level and q[best] - q[level] <= h:
        return level
    return best


@numba.njit(cache=True, error_model="numpy", boundscheck=False)
def _decide_step(
    o,
    o_raw,
    f,
    i_sig,
    i_valves,
    powers,
    level_of_code,
    hist,
    ring_rows,
    lp,
    alpha,
    state,
    off,
    noise,
    level_forces,
    i_ratio,
    e_fbuf,
    e_ibuf,
    e_points,
    e_steps,
    e_v_loss,
    e_n_rails,
    with_estimate,
    mean,
    inv_std,
    wts,
    bs,
    bufs,
    hysteresis,
    dwell_periods,
    dwell_hysteresis,
):  # pragma: no cover - compiled
    """A whole decision in one call: the features (:func:`_features_step`), with
    ``with_estimate`` the nominal-model estimate (``exo_env.plant.nominal_estimator.
    estimate_packed`` on ``o_raw``, the observation as the environment gives it, as in training)
    in the feature vector's last three entries (ê [°], ê̇ [rad/s], d̂ [N·m]; without it the
    estimator's arrays are unread stand-ins of their types), the network
    (:func:`standardised_mlp_logits`, its logits left in ``bufs[-1]``) and the choice
    (:func:`_choose_level`). Returns the chosen level, or -1 if ``o``'s valve command is no
    force level. The arguments are flat on purpose: packed into tuples they cost numba's
    dispatch 1.7 µs more per decision (13.2 against 14.9 µs in a tight loop)."""
    level = _features_step(
        o,
        f,
        i_sig,
        i_valves,
        powers,
        level_of_code,
        hist,
        ring_rows,
        lp,
        alpha,
        state,
        off,
        noise,
        level_forces,
        i_ratio,
    )
    if level < 0:
        return -1
    if with_estimate:
        d = estimate_packed(o_raw, e_fbuf, e_ibuf, e_points, e_steps, e_v_loss, e_n_rails)
        e_x0 = e_fbuf[PACKED_X0:PACKED_FORCES]
        n = f.shape[0] - 3
        f[n], f[n + 1], f[n + 2] = np.degrees(e_x0[0]), e_x0[1], d
    q = standardised_mlp_logits(f, mean, inv_std, wts, bs, bufs)
    return _choose_level(q, level, hysteresis, state[STATE_HELD], dwell_periods, dwell_hysteresis)


@numba.njit(cache=True, error_model="numpy", boundscheck=False)
def _fill_features(
    o,
    f,
    i_sig,
    i_valves,
    powers,
    level_of_code,
    hist,
    pos,
    rows,
    lp,
    alpha,
    started,
    level_before,
    off,
    noise,
    level_forces,
    i_ratio,
):
    """:meth:`FeatureBuilder.features` compiled: fills ``f`` from the observation ``o`` and the
    builder's memory (``hist``, the ring of past signals, and ``lp``, the low-passes' states,
    both updated in place; ``rows``: the ring's rows of the signals each lag back); returns the
    level of ``o``'s valve command, or -1 if it is none. ``i_sig``: the observation indices of
    φ2, φ2*, φ̇2, φ̇2*, M_ext, ψ, ψ̇; ``pos``: the ring's row to write; ``off``: the offsets of
    the memory, the low-passes, the levels and the noise in ``f`` (n_obs, o_mem, o_lp, o_lev,
    n_levels, o_noise); with a sixth signal (``hist`` of six columns) ``level_forces`` [N] and
    ``i_ratio``, the index of dz1/dψ, give it: F_level · dz1/dψ."""
    n_obs, o_mem, o_lp, o_lev, n_levels, o_noise = off[0], off[1], off[2], off[3], off[4], off[5]
    code = 0
    for k in range(4):
        v = np.rint(o[i_valves[k]])
        if v < 0.0 or v >= powers[1]:  # powers[1] = the rails per chamber
            return -1
        code += int(v) * powers[k]
    if code < 0 or code >= level_of_code.shape[0] or level_of_code[code] < 0:
        return -1
    level = level_of_code[code]
    n_sig = hist.shape[1]
    s = np.empty(n_sig)
    s[0] = o[i_sig[0]] - o[i_sig[1]]
    s[1] = o[i_sig[2]] - o[i_sig[3]]
    for k in range(2, 5):
        s[k] = o[i_sig[k + 2]]
    if n_sig > 5:
        s[5] = level_forces[level] * o[i_ratio]
    if not started:  # no past yet: the present stands in for it (differences 0)
        for r in range(hist.shape[0]):
            for k in range(n_sig):
                hist[r, k] = s[k]
        for r in range(lp.shape[0]):
            for k in range(n_sig):
                lp[r, k] = s[k]
        level_before = level
    for i in range(f.shape[0]):
        f[i] = 0.0
    for i in range(n_obs):
        f[i] = o[i]
    for k in range(n_sig):
        f[n_obs + k] = s[k]
    for j in range(rows.shape[0]):  # the differences to the signals j-th lag periods back
        for k in range(n_sig):
            f[o_mem + j * n_sig + k] = s[k] - hist[rows[j], k]
    for r in range(lp.shape[0]):  # first-order low-passes: m += α (s − m)
        for k in range(n_sig):
            lp[r, k] += alpha[r] * (s[k] - lp[r, k])
            f[o_lp + r * n_sig + k] = lp[r, k]
    f[o_lev + level] = 1.0
    f[o_lev + n_levels + level_before] = 1.0
    for i in range(noise.shape[0]):
        f[o_noise + i] = noise[i]
    for k in range(n_sig):
        hist[pos, k] = s[k]
    return level


# ------------------------------------------------------------------------------ network
def relu_mlp_logits(layers: Layers, x: np.ndarray) -> np.ndarray:
    """Logits of an MLP with ReLU hidden layers for ``x`` (one row or a batch), float32 as trained."""
    h = np.asarray(x, dtype=np.float32)
    for w, b in layers[:-1]:
        h = np.maximum(h @ w.T + b, np.float32(0.0))
    w, b = layers[-1]
    return h @ w.T + b


@numba.njit(cache=True, error_model="numpy", boundscheck=False)
def standardised_mlp_logits(f, mean, inv_std, wts, bs, bufs):  # pragma: no cover - compiled
    """Logits of the ReLU MLP for one feature vector ``f`` (float64), standardised as
    ``(f - mean) * inv_std`` and cast to float32: the decision's compiled path, equal to
    :func:`relu_mlp_logits` up to float32 rounding (the products summed in another order).

    ``wts``, ``bs``: tuples of the layers' transposed weights (n_in, n_out) and biases, float32;
    ``bufs``: one float32 scratch vector per layer input and output (``bufs[0]`` the features).
    Each layer is accumulated input by input (y += x_i W_i), so the inner loop runs over a
    contiguous row and vectorises without reordering a sum, and an input the ReLU zeroed costs
    nothing: about half of each hidden layer's."""
    x = bufs[0]
    for i in range(f.shape[0]):
        x[i] = np.float32((f[i] - mean[i]) * inv_std[i])
    n_layers = len(wts)
    for k in range(n_layers):
        wt = wts[k]
        b = bs[k]
        y = bufs[k + 1]
        n_in, n_out = wt.shape
        for j in range(n_out):
            y[j] = b[j]
        for i in range(n_in):
            xi = x[i]
            if xi != 0.0:
                for j in range(n_out):
                    y[j] += xi * wt[i, j]
        if k < n_layers - 1:
            for j in range(n_out):
                if y[j] < 0.0:
                    y[j] = 0.0
        x = y
    return x


def write_weights(path: str | Path, layers: Layers) -> Path:
    """``policy_weights.npz`` of ReLU layers [(W (n_out, n_in), b), …, action head] (arrays
    only, as :func:`agents.mlp_policy.read_weights` reads them)."""
    path = Path(path)
    layers = checked_layers(layers, str(path))
    return write_layer_arrays(path, layers, {"format_version": np.array(1), "activation": np.array(ACTIVATION)})


def load_layers(path: str | Path) -> Layers:
    """The ReLU layers of a ``policy_weights.npz`` (``allow_pickle=False``); ValueError naming
    the file for another activation or a malformed file."""
    path = Path(path)
    data, layers = read_weights(path, "activation")
    if str(data["activation"]) != ACTIVATION:
        raise ValueError(f"{path}: activation {str(data['activation'])!r}, this policy uses {ACTIVATION!r}")
    return checked_layers(layers, str(path))


def restraint_threshold(h: float, held: int, dwell_periods: int, dwell_h: float) -> float:
    """The hysteresis [logits] of a decision: ``h``, or ``dwell_h`` if larger while the previous
    level has been applied for ``dwell_periods`` periods or fewer since the switch to it
    (``held``)."""
    return max(h, dwell_h) if held <= dwell_periods else h


def hysteresis_choice(logits: np.ndarray, previous: int, h: float) -> int:
    """The level to apply: the argmax of ``logits``, unless the ``previous`` level (applied over
    the last period; < 0: none) is within ``h`` logits of it, in which case it is kept
    (h ≤ 0: the plain argmax)."""
    best = int(np.argmax(logits))
    if h <= 0.0 or previous < 0 or best == previous:
        return best
    return previous if logits[best] - logits[previous] <= h else best


# ------------------------------------------------------------------------------ controller
class DaggerController:
    """The imitation of ``mpc-long`` with memory as a controller (``name = "dagger"``).

    ``policy_dir`` (default ``agents/policies/dagger``) holds ``policy_weights.npz``,
    ``normalization.json`` and ``policy.json``; ``hysteresis`` [logits] replaces the value
    chosen in training (None: ``policy.json``'s ``hysteresis_logits``); ``dwell_periods`` D and
    ``dwell_hysteresis`` h_D [logits] the dwell restraint (None: ``policy.json``'s
    ``dwell_periods`` and ``dwell_hysteresis_logits``, 0 if absent: none). ``reset`` checks that
    the environment's observation names, rails and force levels are those the policy was trained
    with (``ValueError`` naming the mismatch). ``act`` builds the features (memory and, where the
    policy reads it, the nominal estimate included), standardises them, runs the MLP (float32,
    compiled: :func:`standardised_mlp_logits`) and returns the chosen level's valve command.
    ``required_preview_steps`` and ``required_env_options`` are the trained environment's
    reference preview and torque preview (the harness builds its environment with them).
    """

    name = "dagger"

    def __init__(
        self,
        policy_dir: str | Path | None = None,
        hysteresis: float | None = None,
        dwell_periods: int | None = None,
        dwell_hysteresis: float | None = None,
    ) -> None:
        d = Path(policy_dir) if policy_dir is not None else DEFAULT_POLICY_DIR
        missing = [f for f in POLICY_FILES if not (d / f).is_file()]
        if missing:
            raise FileNotFoundError(
                f"dagger policy directory {d} lacks {', '.join(missing)}; train one with "
                "python -m tools.dagger.train --config configs/dagger.yaml --out OUT_DIR and pass policy_dir=OUT_DIR"
            )
        self.policy_dir = d
        self.meta = read_json_object(d / "policy.json")
        for key in ("observation_names", "n_rails", "force_level_commands", "memory_lags", "net_arch", "env_kwargs"):
            if key not in self.meta:
                raise ValueError(f"{d / 'policy.json'}: missing key '{key}'")
        self._names = tuple(self.meta["observation_names"])
        self._commands = np.asarray(self.meta["force_level_commands"], dtype=np.int64)
        self.builder = FeatureBuilder(
            self._names,
            self._commands,
            int(self.meta["n_rails"]),
            self.meta["memory_lags"],
            self.meta.get("filter_time_constants", ()),
            self.meta.get("actuator_level_forces_n"),
            GruEstimator.load(d / ESTIMATOR_FILE) if self.meta.get("estimator") else None,
        )
        stats = read_json_object(d / "normalization.json")
        try:
            self._mean = np.asarray(stats["mean"], dtype=np.float64)
            std = np.asarray(stats["std"], dtype=np.float64)
            stat_names = list(stats["feature_names"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{d / 'normalization.json'}: needs feature_names, mean, std ({exc})") from None
        settings = self.meta.get("nominal_estimator")
        if settings is not None and not isinstance(settings, dict):
            raise ValueError(
                f"{d / 'policy.json'}: 'nominal_estimator' must be a mapping of settings, got {settings!r}"
            )
        try:
            self.nominal = None if settings is None else NominalEstimator(**settings)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{d / 'policy.json'}: nominal_estimator: {exc}") from None
        self.feature_names = list(self.builder.names) + (list(NOMINAL_ESTIMATE_NAMES) if self.nominal else [])
        n = self.n_inputs = len(self.feature_names)
        if stat_names != self.feature_names or self._mean.shape != (n,) or std.shape != (n,):
            raise ValueError(f"{d / 'normalization.json'}: statistics of other features than policy.json's")
        if not (np.all(np.isfinite(std)) and np.all(std > 0) and np.all(np.isfinite(self._mean))):
            raise ValueError(f"{d / 'normalization.json'}: std must be finite and > 0, mean finite")
        self._inv_std = 1.0 / std
        self.layers = load_layers(d / WEIGHTS_FILE)
        arch = [w.shape[0] for w, _ in self.layers[:-1]]
        shape = (self.layers[0][0].shape[1], self.layers[-1][0].shape[0])
        if arch != [int(k) for k in self.meta["net_arch"]] or shape != (self.n_inputs, len(self._commands)):
            raise ValueError(
                f"{d / WEIGHTS_FILE}: hidden layers {arch}, {shape[0]} inputs, {shape[1]} logits; policy.json "
                f"describes {self.meta['net_arch']}, {self.n_inputs} features, {len(self._commands)} levels"
            )
        # transposed once (rows = inputs), for the compiled forward pass
        self._wts = tuple(np.ascontiguousarray(w.T) for w, _ in self.layers)
        self._bs = tuple(np.ascontiguousarray(b) for _, b in self.layers)
        self._bufs = tuple(
            [np.zeros(self.n_inputs, dtype=np.float32)] + [np.zeros(len(b), dtype=np.float32) for b in self._bs]
        )
        h = self.meta.get("hysteresis_logits", 0.0) if hysteresis is None else hysteresis
        if isinstance(h, bool) or not isinstance(h, (int, float)) or not np.isfinite(h) or h < 0:
            raise ValueError(f"hysteresis must be a finite number >= 0 [logits], got {h!r}")
        self._hysteresis = float(h)  # fixed: the compiled decision is built with it
        dp = self.meta.get("dwell_periods", 0) if dwell_periods is None else dwell_periods
        if isinstance(dp, bool) or not isinstance(dp, (int, np.integer)) or not 0 <= dp <= MAX_DWELL_PERIODS:
            raise ValueError(f"dwell_periods must be an integer in [0, {MAX_DWELL_PERIODS}] [periods], got {dp!r}")
        hd = self.meta.get("dwell_hysteresis_logits", 0.0) if dwell_hysteresis is None else dwell_hysteresis
        if isinstance(hd, bool) or not isinstance(hd, (int, float)) or not np.isfinite(hd) or hd < 0:
            raise ValueError(f"dwell_hysteresis must be a finite number >= 0 [logits], got {hd!r}")
        self._dwell = (int(dp), float(hd))
        env = self.meta["env_kwargs"]
        self.required_preview_steps = int(env.get("preview_steps", 0))
        self.required_env_options = {"preview_torque": True} if env.get("preview_torque") else {}
        self.last_logits = np.zeros(len(self._commands), dtype=np.float32)
        self.last_level = -1
        # the decision's one compiled call (without a learned estimator, whose step is separate)
        self._f = np.zeros(self.n_inputs)
        self._fused = None  # the one-call decision's arguments after the observations and f (set by reset)
        self._one_call = self.builder.estimator is None  # (False: step by step, a learned estimator's path)
        self._tail = (self._mean, self._inv_std, self._wts, self._bs, self._bufs, self._hysteresis, *self._dwell)
        self._stand_in: tuple[Any, ...] | None = None  # the estimator's arrays where the policy reads none

    @property
    def hysteresis(self) -> float:
        """h [logits], fixed at construction (``hysteresis=`` or ``policy.json``'s)."""
        return self._hysteresis

    @property
    def dwell(self) -> tuple[int, float]:
        """The dwell restraint (D [periods], h_D [logits]), fixed at construction."""
        return self._dwell

    def reset(self, seed: int | None, description: Any) -> None:
        check_trained_for(f"dagger policy {self.policy_dir}", self._names, self.meta["n_rails"], description)
        if not np.array_equal(description.force_levels.commands, self._commands):
            raise ValueError(
                f"dagger policy {self.policy_dir}: the environment's force levels differ from the policy's"
            )
        self.builder.reset(description.noise)
        if self.nominal is not None:
            self.nominal.reset(description)
            # the one-call decision with the estimator (its arrays are the reset's)
            self._fused = (*self.builder.compiled_arrays(), *self.nominal.packed_arrays(), True, *self._tail)
        elif self._one_call:
            if self._stand_in is None:  # arrays of the estimator's types, never read (with_estimate False)
                stand_in = NominalEstimator()
                stand_in.reset(description)
                self._stand_in = stand_in.packed_arrays()
            self._fused = (*self.builder.compiled_arrays(), *self._stand_in, False, *self._tail)
        self.last_level = -1

    def features(self, obs: np.ndarray) -> np.ndarray:
        """The policy's inputs for the episode's next observation (advances the memory and the
        estimator): the builder's features, then the nominal estimate if the policy reads one."""
        f = self.builder.features(obs)
        if self.nominal is None:
            return f
        return np.concatenate([f, nominal_estimate_features(self.nominal, obs)])

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """The force levels' logits for the episode's next observation (advances the memory);
        a new array each call."""
        f = self.features(obs)
        return standardised_mlp_logits(f, self._mean, self._inv_std, self._wts, self._bs, self._bufs).copy()

    def decide(self, obs: np.ndarray) -> int:
        """The force-level index for the episode's next observation (hysteresis applied);
        ``last_logits`` holds its logits until the next decision."""
        if self._one_call and self._fused is not None:  # features, network and choice in one compiled call
            o = np.asarray(obs, dtype=np.float64)
            level = _decide_step(o, np.asarray(obs), self._f, *self._fused)
            if level < 0:
                self.builder.level_of(o)  # raises, naming the valve command
            self.last_logits = self._bufs[-1]  # the kernel's output buffer: no copy on the decision's path
            self.last_level = level
            return level
        f = self.features(obs)
        q = standardised_mlp_logits(f, self._mean, self._inv_std, self._wts, self._bs, self._bufs)
        self.last_logits = q
        h = restraint_threshold(self.hysteresis, self.builder.periods_held, *self._dwell)
        if h > 0.0:
            self.last_level = hysteresis_choice(q, self.builder.previous_level, h)
        else:
            self.last_level = int(q.argmax())  # hysteresis_choice with h = 0, without its call
        return self.last_level

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self._commands[self.decide(obs)].copy()
