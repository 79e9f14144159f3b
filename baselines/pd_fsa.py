"""Reactive baseline: PD + torque compensation + acceleration feed-forward + force switching (thesis §4.1).

Force reference (our frame: φ̈2 = K_hyd (M_hyd + M_ext), K_hyd = 1/J_eff, + = extension)::

    F*    = F_PD + (M_ff - M_ext) / (dz1/dψ)                         (measured ratio)
    F_PD  = (K_P + K_D s)/(τ_lp s + 1) e,   e = φ2* - φ2            (thesis Eq. 4.7)
    M_ff  = φ̈2*/K_hyd = J_eff(φ1, φ2) φ̈2*                          (linear model, Eq. 3.80)

then FSA1 or FSA2 (:mod:`baselines.fsa`) picks the force level. The thesis's G_PD carries a
minus sign because its K_hyd is negative (its φ2 runs the other way); in our frame K_hyd > 0 and
a positive angle error asks for more extension force. The derivative acts on the measured shank
rate (``(K_P e + K_D ė)/(τ_lp s + 1)`` is the thesis's transfer function and avoids
differentiating the noisy angle); the low-pass is discretised exactly at the control period,
``y ← a y + (1 - a) u`` with ``a = exp(-Ts/τ_lp)``, and starts at its first input.

Where the PD acts. The thesis designs its PD on the open loop of Eq. 4.6,
``K_hyd dz1/dψ0 / (s (s + K_ext β_eq)(τ_F s + 1))``: the PD output is multiplied by dz1/dψ0
before it becomes a torque, so it is a force reference and K_P, K_D are in N/rad and N·s/rad.
That reading reproduces the thesis's Table 4.2 exactly (closed-loop bandwidth 9.9 rad/s,
overshoot 8.3 %, rise time 0.20 s, settling time 0.88 s with K_hyd = 2.4, dz1/dψ0 = 0.09 m/rad,
β_eq = 1, τ_F = 1.65 ms); reading them as N·m/rad gives 58 rad/s and 49 % instead. The default
is therefore ``pd_domain="force"``; ``"torque"`` applies the same formula to the torque
reference (gains in N·m/rad and N·m·s/rad).

Torque compensation uses the measured external torque M_ext (friction + GRF + passive terms,
observation ``ext_torque``) when the environment has a torque sensor (``torque_sensor`` = 1).
Without a sensor there is no compensation (``no_sensor_ext_torque="zero"``, the thesis's
Table 6.1), or, optionally, the nominal value of M_ext along the reference from the gait's
inverse dynamics in the observation, M_ext* = J_eff φ̈2* - M_knee* - β_eq ψ̇*
(``"reference"``; then M_hyd* = PD + M_knee* + β_eq ψ̇*, the reference torque plus friction
compensation).

Tuning (embedded gait, nominal scenario: small noise, torque sensor, contact-model GRF; means
over seeds 0–49). The thesis's gains (K_P = 106.2 N/rad, K_D = 29.5 N·s/rad, τ_lp = 45.8 ms,
F_b = 250 N) are far too weak for this plant: every episode ends at the 20° error bound (the PD
adds under 2 N per degree of error while neighbouring force levels lie 60–220 N apart). Re-tuned
by the thesis's procedure (raise the loop gain, keeping the controller's zero K_P/K_D = 3.6 rad/s
and its filter pole 1/τ_lp = 21.8 rad/s, until the simulated tracking meets the ±3° design
specification): gain ×11, ×15, ×16, ×20 give max |angle error| of 5.7°, 4.1°, 2.9°, 2.4° over
the 50 seeds; ×20 was taken for its margin, i.e. K_P = 2124 N/rad, K_D = 590 N·s/rad
(≈ 190 N·m/rad and 53 N·m·s/rad at dz1/dψ = 0.09 m/rad). F_b was re-swept at that gain (0, 100,
150, 200, 250, 300, 400 N): 250 N stays the best trade-off (e_φ 0.74°, 34 J, 22 force switches; F_b = 0, i.e. FSA1:
1.07°, 87 J, 33 switches; 400 N: 1.38°, 30 J) — the thesis's choice is kept. The K_hyd of the
linear model is re-evaluated at the measured foot and shank angles every period
(``knee_gain=None``; along the reference gait it varies only between 2.17 and 2.24 kg⁻¹m⁻²)
instead of the thesis's single design point.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from baselines.base import ObservationIndex, check_choices
from baselines.fsa import (
    FSA_KINDS,
    chamber_volumes_at_knee,
    fsa1,
    fsa2,
    model_arrays,
    switching_energies,
)
from exo_env.env import EnvDescription
from exo_env.plant.leg import mass_matrix

# --- positions in the observation-index array (``observation_layout``) --------------------------
OB_ANGLE, OB_RATE, OB_ANGLE_REF, OB_RATE_REF, OB_ACCEL_REF = 0, 1, 2, 3, 4
OB_TORQUE_REF, OB_KNEE_ANGLE, OB_KNEE_RATE_REF, OB_FOOT, OB_RATIO, OB_EXT, OB_SENSOR = 5, 6, 7, 8, 9, 10, 11
OB_VALVE = 12  # 4 entries: valve_a .. valve_d
OB_PREVIEW = 16  # then (shank_angle_ref_pK, shank_rate_ref_pK) for K = 1 .. n_preview
_BASE_NAMES = (
    "shank_angle",
    "shank_rate",
    "shank_angle_ref",
    "shank_rate_ref",
    "shank_accel_ref",
    "knee_torque_ref",
    "knee_angle",
    "knee_rate_ref",
    "foot_angle",
    "transmission_ratio",
    "ext_torque",
    "torque_sensor",
    "valve_a",
    "valve_b",
    "valve_c",
    "valve_d",
)
NO_SENSOR_MODES = ("reference", "zero")
PD_DOMAINS = ("force", "torque")


def observation_layout(description: EnvDescription, n_preview: int = 0) -> np.ndarray:
    """Observation positions of the measurements the classical controllers read (``OB_*`` order),
    with the first ``n_preview`` previewed references; a clear error if one is missing."""
    idx = ObservationIndex(description.observation_names)
    names = list(_BASE_NAMES)
    for k in range(1, n_preview + 1):
        names += [f"shank_angle_ref_p{k}", f"shank_rate_ref_p{k}"]
    missing = [n for n in names if not hasattr(idx, n)]
    if missing:
        hint = ""
        if any("_ref_p" in n for n in missing):
            hint = f" (make the environment with preview_steps >= {n_preview})"
        raise ValueError(f"observation lacks {', '.join(missing)}{hint}")
    return np.array([getattr(idx, n) for n in names], dtype=np.int64)


@numba.njit(cache=True)
def previous_level(obs: np.ndarray, ix: np.ndarray, n_rails: int, level_of_code: np.ndarray) -> int:
    """Force level of the previous valve command (observation ``valve_a .. valve_d``)."""
    code = 0
    for i in range(3, -1, -1):
        code = code * n_rails + int(obs[ix[OB_VALVE + i]] + 0.5)
    return level_of_code[code]


@numba.njit(cache=True)
def knee_inertia(obs: np.ndarray, ix: np.ndarray, L: np.ndarray, fixed_gain: float) -> float:
    """1/K_hyd = J_eff [kg·m²] at the measured foot and shank angles (or 1/fixed_gain if > 0)."""
    if fixed_gain > 0.0:
        return 1.0 / fixed_gain
    _, m12, m22 = mass_matrix(obs[ix[OB_FOOT]], obs[ix[OB_ANGLE]], L)
    return m12 + m22


@numba.njit(cache=True)
def external_torque(obs: np.ndarray, ix: np.ndarray, j_eff: float, beta_nms: float, no_sensor_mode: int) -> float:
    """M_ext [N·m] for the model: measured with a sensor; otherwise its nominal value along the
    reference, J_eff φ̈2* - M_knee* - β_eq ψ̇* (``no_sensor_mode`` 0), or 0 (mode 1)."""
    if obs[ix[OB_SENSOR]] > 0.5:
        return obs[ix[OB_EXT]]
    if no_sensor_mode == 0:
        return j_eff * obs[ix[OB_ACCEL_REF]] - obs[ix[OB_TORQUE_REF]] - beta_nms * obs[ix[OB_KNEE_RATE_REF]]
    return 0.0


# --- parameter array of the compiled step -------------------------------------------------------
P_KP, P_KD, P_A_LP, P_FSA, P_W, P_BAND, P_GAIN, P_BETA, P_NOSENSOR, P_COMP, P_FF, P_PDFORCE = range(12)
P_SIZE = 12
# --- controller state: low-pass output, "filter started" flag, last torque reference ---------------
ST_LP, ST_STARTED, ST_TORQUE, ST_FORCE = 0, 1, 2, 3
ST_SIZE = 4


@numba.njit(cache=True)
def pd_fsa_step(
    obs: np.ndarray,
    ix: np.ndarray,
    P: np.ndarray,
    L: np.ndarray,
    T: np.ndarray,
    H: np.ndarray,
    forces: np.ndarray,
    commands: np.ndarray,
    rails: np.ndarray,
    beta0: float,
    n_rails: int,
    level_of_code: np.ndarray,
    state: np.ndarray,
    vol: np.ndarray,
    e_sh: np.ndarray,
) -> int:
    """One decision of PD + FSA; returns the force level (updates ``state``)."""
    e = obs[ix[OB_ANGLE_REF]] - obs[ix[OB_ANGLE]]  # φ2* - φ2 [rad]
    de = obs[ix[OB_RATE_REF]] - obs[ix[OB_RATE]]  # φ̇2* - φ̇2 [rad/s]
    u = P[P_KP] * e + P[P_KD] * de
    if state[ST_STARTED] > 0.5:
        state[ST_LP] = P[P_A_LP] * state[ST_LP] + (1.0 - P[P_A_LP]) * u
    else:
        state[ST_LP] = u
        state[ST_STARTED] = 1.0
    j_eff = knee_inertia(obs, ix, L, P[P_GAIN])
    ratio = max(obs[ix[OB_RATIO]], 1e-6)  # dz1/dψ [m/rad]
    # the PD acts on the force reference (thesis) or on the torque reference
    torque = state[ST_LP] * ratio if P[P_PDFORCE] > 0.5 else state[ST_LP]
    if P[P_FF] > 0.5:
        torque += j_eff * obs[ix[OB_ACCEL_REF]]  # φ̈2*/K_hyd
    if P[P_COMP] > 0.5:
        torque -= external_torque(obs, ix, j_eff, P[P_BETA], int(P[P_NOSENSOR]))
    f_ref = torque / ratio
    state[ST_TORQUE] = torque
    state[ST_FORCE] = f_ref
    k_prev = previous_level(obs, ix, n_rails, level_of_code)
    if P[P_FSA] < 0.5:
        return fsa1(f_ref, forces, k_prev, P[P_W])
    chamber_volumes_at_knee(obs[ix[OB_KNEE_ANGLE]], T, H, vol)
    switching_energies(k_prev, commands, rails, vol, beta0, e_sh)
    return fsa2(f_ref, forces, k_prev, P[P_BAND], e_sh)


class PDFSAController:
    """PD + torque compensation + feed-forward + FSA1/FSA2 (thesis §4.1).

    Parameters (units):
        fsa: ``"fsa1"`` or ``"fsa2"``.
        kp: K_P [N/rad] (``pd_domain="force"``) or [N·m/rad] (``"torque"``); thesis 106.2,
            re-tuned 2124 (see the module docstring).
        kd: K_D [N·s/rad] or [N·m·s/rad]; thesis 29.5, re-tuned 590.
        lowpass_tau_s: τ_lp [s] of the PD's low-pass (thesis 0.0458; 0 = no filter).
        fsa1_weight_n: FSA1's switching penalty W [N] (default 0: nearest level).
        force_band_n: FSA2's force band F_b [N] (thesis 250).
        pd_domain: ``"force"`` (the PD output is a force, as in the thesis's design) or
            ``"torque"`` (it is a torque, divided by dz1/dψ like the other terms).
        knee_gain: fixed K_hyd = 1/J_eff [1/(kg·m²)] of the linear model, or None to evaluate it at
            the measured foot and shank angles every period.
        torque_compensation: subtract M_ext (measured; without a sensor see below).
        accel_feedforward: add J_eff φ̈2*.
        no_sensor_ext_torque: M_ext without a torque sensor: ``"zero"`` (no compensation, as the
            thesis's Table 6.1) or ``"reference"`` (its nominal value along the reference).
    """

    def __init__(
        self,
        fsa: str = "fsa2",
        kp: float = 2124.0,
        kd: float = 590.0,
        lowpass_tau_s: float = 0.0458,
        fsa1_weight_n: float = 0.0,
        force_band_n: float = 250.0,
        pd_domain: str = "force",
        knee_gain: float | None = None,
        torque_compensation: bool = True,
        accel_feedforward: bool = True,
        no_sensor_ext_torque: str = "zero",
    ) -> None:
        check_choices(
            fsa=(fsa, FSA_KINDS),
            pd_domain=(pd_domain, PD_DOMAINS),
            no_sensor_ext_torque=(no_sensor_ext_torque, NO_SENSOR_MODES),
        )
        for name, v in (
            ("kp", kp),
            ("kd", kd),
            ("lowpass_tau_s", lowpass_tau_s),
            ("fsa1_weight_n", fsa1_weight_n),
            ("force_band_n", force_band_n),
        ):
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        valid_gain = isinstance(knee_gain, (int, float)) and math.isfinite(knee_gain) and knee_gain > 0
        if knee_gain is not None and not valid_gain:
            raise ValueError(f"knee_gain must be None or a positive number [1/(kg m^2)], got {knee_gain!r}")
        self.name = f"pd-{fsa}"
        self.fsa = fsa
        self.kp, self.kd, self.tau = float(kp), float(kd), float(lowpass_tau_s)
        self.fsa1_weight_n, self.force_band_n = float(fsa1_weight_n), float(force_band_n)
        self.pd_domain = pd_domain
        self.knee_gain = knee_gain
        self.torque_compensation, self.accel_feedforward = bool(torque_compensation), bool(accel_feedforward)
        self.no_sensor_ext_torque = no_sensor_ext_torque
        self._ready = False

    def reset(self, seed: int | None, description: EnvDescription) -> None:
        d = description
        self._ix = observation_layout(d)
        P = np.zeros(P_SIZE)
        P[P_KP], P[P_KD] = self.kp, self.kd
        P[P_A_LP] = math.exp(-d.dt / self.tau) if self.tau > 0 else 0.0
        P[P_FSA] = FSA_KINDS.index(self.fsa)
        P[P_W], P[P_BAND] = self.fsa1_weight_n, self.force_band_n
        P[P_GAIN] = self.knee_gain if self.knee_gain is not None else 0.0
        P[P_BETA] = d.leg.knee_friction_nms
        P[P_NOSENSOR] = NO_SENSOR_MODES.index(self.no_sensor_ext_torque)
        P[P_COMP], P[P_FF] = float(self.torque_compensation), float(self.accel_feedforward)
        P[P_PDFORCE] = float(self.pd_domain == "force")
        self._P = P
        self._model = model_arrays(d)
        self._state = np.zeros(ST_SIZE)
        self._vol = np.zeros(4)
        self._esh = np.zeros(len(self._model.forces))
        self._ready = True

    @property
    def last_force_reference_n(self) -> float:
        """F* [N] of the last decision (for plots and tests)."""
        return float(self._state[ST_FORCE])

    @property
    def last_torque_reference_nm(self) -> float:
        """M_hyd* [N·m] of the last decision."""
        return float(self._state[ST_TORQUE])

    def act(self, obs: np.ndarray) -> np.ndarray:
        if not self._ready:
            raise RuntimeError(f"{self.name}: call reset(seed, description) before act()")
        k = pd_fsa_step(
            obs,
            self._ix,
            self._P,
            *self._model,
            self._state,
            self._vol,
            self._esh,
        )
        return self._model.commands[k].copy()
