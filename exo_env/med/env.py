"""MedSwing-v0: the swing of a prosthetic leg actuated by a momentum exchange device (MED)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from exo_env.gait import GaitCycle, load_gait
from exo_env.med import cgb as K
from exo_env.med import env_kernel as EK
from exo_env.med import gait_kernel as GK
from exo_env.med.env_kernel import BASE_NAMES, CMG_NAMES
from exo_env.med.gait_plant import MED_SEGMENTS, GaitPlant, gait_plant, toe_clearance
from exo_env.med.params import ActuatorParams, CgbParams, cgb_array, load_actuator, load_cgb, table1_bounds
from exo_env.med.state_map import RecordedSwing, recorded_swing
from exo_env.plant.jit import entry_point
from exo_env.sensors import NoiseSpec

DEFAULT_GAIT = "opensim_subject01"
DEFAULT_CGB = "kreuk2021_table2"
PLANTS = ("cgb", "gait")

#: ``noise="small"``: the ``noise`` scenario of exo_harness/med_swing.py (assumed; the thesis measures exactly).
NOISE_PRESETS = {
    "none": NoiseSpec(),
    "small": NoiseSpec(angle_std_rad=math.radians(0.5), rate_std_rad_s=0.05),
}
DISTURBANCE_SEGMENTS = {"swing_leg": K.DIST_SWING_TORQUE, "stance_leg": K.DIST_STANCE_TORQUE, "hip": K.DIST_HIP_PUSH}
GAIT_T_MAX = 2.5  # s; plant="gait": the prescribed-input table spans 3 s from toe-off
RANDOMIZE_KEYS = ("initial_state", "z_ref_range", "params")
INITIAL_STATE_STD = (0.01, 0.05)  # rad, rad/s (the MedSwingEnv docstring)


@dataclasses.dataclass(frozen=True)
class MedEnvDescription:
    """What a controller may know about MedSwing-v0 before it runs: the *nominal* CGB (not the
    plant's when randomised), the actuator, the target, the gait's c_hip and swing duration."""

    observation_names: tuple[str, ...]
    dt: float
    torque_limits: tuple[float, float]
    actuator: ActuatorParams
    cgb: CgbParams
    z_ref: float
    c_hip_m: float
    gait: str
    swing_duration_s: float
    reward_weights: tuple[float, float]
    reward_scale: float
    noise: NoiseSpec
    env_id: str = "exo_env/MedSwing-v0"  # which environment this describes
    action_space: spaces.Space | None = None  # what act() returns: the torque (N·m) or the CMG gimbal rate (rad/s)
    plant: str = "cgb"  # "cgb" or "gait": the simulated plant (the model above is the CGB either way)

    def index(self, name: str) -> int:
        """Position of a named measurement in the observation vector."""
        return self.observation_names.index(name)


WALKER_CGB = "walker"  # cgb / model_cgb: the CGB fitted to the gait's own swing (its sidecar's cgb_params)


def _is_walker(spec: Any) -> bool:
    return isinstance(spec, str) and spec == WALKER_CGB


def walker_cgb(cycle: GaitCycle) -> CgbParams:
    """The CGB fitted to ``cycle``'s own right swing, named by its sidecar key ``cgb_params`` (a
    preset in ``configs/med/cgb/`` or a YAML path, relative to the sidecar's folder). A cycle
    without the key is a ``ConfigError`` that says how to fit one."""
    from exo_env.gait.sidecar import sidecar_config
    from exo_env.params import ConfigError

    target = sidecar_config(cycle, "cgb_params", "med/cgb")
    if target is None:
        raise ConfigError(
            f"{cycle.name}.json: cgb='walker' needs the sidecar key 'cgb_params' (the CGB fitted to this walker's "
            f"swing): fit it with exo fit-cgb --gait {cycle.name} --out {cycle.name}_cgb.yaml and name that file there"
        )
    try:
        return load_cgb(target)
    except (ConfigError, OSError) as exc:
        raise ConfigError(f"{cycle.name}.json: sidecar key 'cgb_params': {exc}") from None


def _number(name: str, value: Any, low: float, high: float, *, low_open: bool = False) -> float:
    try:
        if isinstance(value, (bool, str)):
            raise TypeError
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < low or v > high or (low_open and v == low):
        raise ValueError(f"{name} must lie in {'(' if low_open else '['}{low}, {high}], got {value!r}")
    return v


class MedSwingEnv(gym.Env):
    """
    ## Description

    The swing of a prosthetic leg (the right leg) driven by a momentum exchange device (MED): a
    scissor pair of control-moment gyroscopes that puts a free moment on the shank, after Kreuk
    (2021). The walker is a compass-gait biped (CGB): two rigid kneeless legs with point masses
    and a hip mass; the human's own joint torques are modelled by virtual gravity (the CGB walks
    on flat ground as if gravity were tilted by φ1, φ2). An episode is one swing, from the
    recorded toe-off of a real gait cycle to heel strike; the task is to land with the
    ankle-to-ankle distance z at heel strike on a target z_ref with little torque. The time the
    swing takes does not matter.

    Physics per control period (``dt``, default 10 ms): RK4 in 1 ms substeps; heel strike is the
    first upward zero crossing of s = θ1 + θ2 after s was negative (the rigid foot passes
    through the ground near mid-swing), located inside the substep by root finding, so z_hs is
    the value at the event (see ``docs/MODEL-MED.md``).

    ## Action Space

    ``Box([0.0], [5.0], float32)``: the MED torque u in N·m (counter-clockwise on the swing leg,
    u > 0 lengthens the step; ``torque_limits`` changes the bounds). With ``actuator="cmg"`` the
    action is the gimbal rate ``Box([-γ̇_max], [γ̇_max])`` rad/s and the torque is
    2 I_Ws Ω cos γ · γ̇ (Eq. 14). Out-of-range actions are clipped (``info["action_clipped"]``);
    non-finite actions raise ``ValueError``.

    ## Observation Space

    A flat ``Box`` (float32); names in ``env.unwrapped.observation_names``; angles in the
    thesis's CGB convention (from the vertical, clockwise positive; θ1 stance, θ2 swing leg):

    | name | meaning | unit |
    |---|---|---|
    | theta1, theta2 | CGB leg angles (stance, swing), with the configured noise | rad |
    | theta1_rate, theta2_rate | their rates, with noise | rad/s |
    | z | ankle-to-ankle distance L sin θ1 - L sin θ2 of the measured angles | m |
    | z_ref | target z at heel strike | m |
    | t_swing | time since toe-off (since the last heel strike in multi-step mode) | s |
    | swing_phase | t_swing / recorded swing duration of the gait | - |
    | prosthetic_swing | 1 while the MED leg is the swing leg, else 0 | - |
    | torque_prev | mean MED torque applied in the last step | N·m |
    | gimbal_angle | CMG only: gimbal angle γ | rad |
    | momentum_remaining | CMG only: H_rem = 2 I_Ws Ω (1 - sin γ) (Eq. 18) | N·m·s |

    ## Rewards

    The return is -s·J1 of the realised swing (Eq. 10 with the thesis's weights): every step
    ``-s Q_u u²`` (u the step's mean torque) and at heel strike ``-s Q_z (z_hs - z_ref)²``;
    defaults Q_z = 1e8 m⁻², Q_u = 1 (N·m)⁻², s = 1e-4, so a 1 cm miss costs 1 and 5 N·m for
    one step 0.0025. A failure is charged as a landing at z = 0; a swing without heel strike
    within ``t_max`` as a landing at the z reached.

    ## Starting State

    The CGB state of the gait's right toe-off (Eqs. 4-6; for ``opensim_subject01``
    [-0.1479, 0.3980, 1.1123, -1.0205]), or of the recorded swing at ``start_phase``; z_ref
    0.7 m. ``randomize`` adds initial-state noise, draws z_ref from a range and the CGB
    parameters within the Table I bounds (total mass fixed).

    ## Episode End

    Terminated at heel strike (``n_steps`` heel strikes in multi-step mode), on failure
    (|θ| > π/2, |θ̇| > 100 rad/s, non-finite state) or when no heel strike occurs within ``t_max``
    (``info["terminated_by"]`` says which). Never truncated.

    ## Arguments

    ``gymnasium.make("exo_env/MedSwing-v0", ...)``:

    * ``plant``: ``"cgb"`` (default) or ``"gait"``: a thigh-shank-foot swing leg on the recorded
      hip path, driven by the recorded inverse-dynamics torques plus a joint impedance, heel strike
      at the recorded heel height (torque actuator, single swing, level ground; docs/MODEL-MED.md);
    * ``med_segment``: ``"shank"`` (default) or ``"thigh"``, the segment the MED acts on (gait plant);
    * ``cgb``: CGB preset in ``configs/med/cgb/`` or a YAML path (default ``"kreuk2021_table2"``),
      or ``"walker"``: the CGB fitted to the gait's own swing, which its sidecar names
      (``cgb_params``; every shipped cycle has one, ``python -m tools.studies.med_walker_cgb``);
    * ``model_cgb``: the CGB parameters the description gives controllers, when they differ from
      the plant's ``cgb`` (a model fitted on another walker: model mismatch; ``"walker"`` as for
      ``cgb``); default ``cgb``;
    * ``gait``: shipped gait name or gait CSV path, for the start state (default ``"opensim_subject01"``);
    * ``z_ref`` (m, default 0.7), ``start_phase`` in [0, 1) (default 0, toe-off; 0.5 the thesis's "50 %");
    * ``actuator``: ``"torque"``, ``"cmg"`` or a YAML path (``configs/med/actuator/``);
      ``torque_limits`` (N·m, default (0, 5); torque actuator only);
    * ``dt`` (s, 0.01), ``substeps`` per step (10);
    * ``noise``: ``"none"`` (default), ``"small"`` (0.5°, 0.05 rad/s) or
      ``{"angle_std_rad", "rate_std_rad_s"}``;
    * ``disturbance``: ``{"segment": "swing_leg" | "stance_leg" | "hip", "amplitude": N·m or N,
      "onset_s": 0, "duration_s": 0.01}`` (a pulse from ``onset_s`` after the episode start; on
      the hip a horizontal force, N);
    * ``slope_rad``: ground slope γ (> 0 downhill); the virtual gravity stays the model's;
    * ``reward_weights`` (Q_z, Q_u), ``reward_scale`` s, ``t_max`` (s after toe-off, per swing, default 1.0);
    * ``randomize``: ``{"initial_state": bool or (σ_θ, σ_θ̇), "z_ref_range": (lo, hi), "params": bool}``;
    * ``reset(options=...)``: ``z_ref``, ``start_phase`` or ``state`` (a CGB state to start from)
      override the configured start for one episode, and with the CMG ``gimbal_angle`` the
      gimbal's angle at swing start (rad; default the actuator's γ0: a gimbal carried over from
      the swing before, ``tools/studies/med_strides.py``);
    * ``n_steps``: heel strikes per episode (default 1); > 1 applies the impact map and
      alternates the legs (the MED torque then acts on whichever leg carries it), for
      parameter sets with a passive gait such as ``"goswami1998"``;
    * ``render_mode``: ``"rgb_array"`` draws the walker, the target and the MED torque.

    ## Info

    Every step (SI units): ``t``, ``x`` (true CGB state), ``z``, ``z_ref``, ``torque``,
    ``momentum_used`` (∫u dt), ``torque_sq_integral`` (∫u² dt), ``med_work`` (MED work on the
    leg), ``heel_strike``, ``n_heel_strikes``, ``terminated_by`` (None, ``"heel_strike"``,
    ``"leg_angle"``, ``"leg_rate"``, ``"non_finite_state"``, ``"no_heel_strike"``),
    ``action_clipped``; after a heel strike ``z_hs``, ``t_hs`` (time of the event since the
    episode start). CMG adds ``gimbal_angle``, ``gimbal_rate``, ``momentum_remaining``,
    ``singular`` (|cos γ| below the configured threshold). The gait-driven leg (``plant="gait"``)
    adds ``toe_clearance``: the toe (MTP) joint's height above its recorded foot-flat stance
    height, m (the harness's minimum toe clearance is its mid-swing dip).

    ## Version History

    * v0: initial release (CGB plant; gait-driven swing-leg plant ``plant="gait"``).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        plant: str = "cgb",
        cgb: str | Path | CgbParams = DEFAULT_CGB,
        gait: str | Path | GaitCycle = DEFAULT_GAIT,
        z_ref: float = 0.7,
        start_phase: float = 0.0,
        actuator: str | Path | ActuatorParams = "torque",
        torque_limits: Sequence[float] | None = None,
        dt: float = 0.01,
        substeps: int = 10,
        noise: str | Mapping[str, float] | NoiseSpec = "none",
        disturbance: Mapping[str, Any] | None = None,
        slope_rad: float = 0.0,
        reward_weights: Sequence[float] = (1e8, 1.0),
        reward_scale: float = 1e-4,
        t_max: float = 1.0,
        randomize: Mapping[str, Any] | None = None,
        n_steps: int = 1,
        render_mode: str | None = None,
        med_segment: str = "shank",
        model_cgb: str | Path | CgbParams | None = None,
    ) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._renderer = None
        if plant not in PLANTS:
            raise ValueError(f"plant must be one of {PLANTS}, got {plant!r}")
        if med_segment not in MED_SEGMENTS:
            raise ValueError(f"med_segment must be one of {MED_SEGMENTS}, got {med_segment!r}")
        self.plant_kind = plant
        self.med_segment = med_segment
        self._gait = plant == "gait"
        self.gait_cycle = gait if isinstance(gait, GaitCycle) else load_gait(gait)
        self.cgb = walker_cgb(self.gait_cycle) if _is_walker(cgb) else load_cgb(cgb)
        if model_cgb is None:
            self.model_cgb = self.cgb
        else:
            self.model_cgb = walker_cgb(self.gait_cycle) if _is_walker(model_cgb) else load_cgb(model_cgb)
        self.actuator = load_actuator(actuator)
        self.swing: RecordedSwing = recorded_swing(self.gait_cycle, self.cgb.leg_length_m)
        L = self.cgb.leg_length_m
        self.z_ref = _number("z_ref", z_ref, 0.0, 2.0 * L, low_open=True)
        self.start_phase = _number("start_phase", start_phase, 0.0, 1.0)
        if self.start_phase >= 1.0:
            raise ValueError(f"start_phase must lie in [0, 1), got {start_phase!r}")
        self.dt = _number("dt", dt, 1e-4, 0.1, low_open=True)
        if not isinstance(substeps, (int, np.integer)) or not 1 <= substeps <= 1000:
            raise ValueError(f"substeps must be an integer in [1, 1000], got {substeps!r}")
        self.substeps = int(substeps)
        self.t_max = _number("t_max", t_max, self.dt, 10.0)
        self.slope_rad = _number("slope_rad", slope_rad, -0.3, 0.3)
        self.reward_scale = _number("reward_scale", reward_scale, 0.0, 1e6)
        try:
            w = tuple(float(v) for v in reward_weights)
        except (TypeError, ValueError):
            w = ()
        if len(w) != 2 or not all(math.isfinite(v) and v >= 0 for v in w):
            raise ValueError(f"reward_weights must be two finite numbers >= 0 (Q_z, Q_u), got {reward_weights!r}")
        self.reward_weights = w
        if not isinstance(n_steps, (int, np.integer)) or not 1 <= n_steps <= 1000:
            raise ValueError(f"n_steps must be an integer in [1, 1000], got {n_steps!r}")
        self.n_steps = int(n_steps)
        self.noise = self._parse_noise(noise)
        self.disturbance = self._parse_disturbance(disturbance)
        self.randomize = self._parse_randomize(randomize)
        self.gait_plant: GaitPlant | None = None
        if self._gait:
            self._check_gait_plant_options()
            shipped = isinstance(gait, str) and gait == self.gait_cycle.name
            self.gait_plant = gait_plant(gait if shipped else self.gait_cycle)
            self._G = self.gait_plant.g_array(self.med_segment, 0.0)

        act = self.actuator
        self.is_cmg = act.kind == "cmg"
        if self.is_cmg:
            if torque_limits is not None:
                raise ValueError("torque_limits applies to the torque actuator; the CMG's limit is its gimbal rate")
            lim = act.gimbal_rate_max_rad_s
            self.action_limits = (-lim, lim)
        else:
            lo, hi = (act.torque_min_nm, act.torque_max_nm) if torque_limits is None else self._limits(torque_limits)
            self.action_limits = (lo, hi)
        self.torque_limits = (act.torque_min_nm, act.torque_max_nm) if self.is_cmg else self.action_limits
        self.action_space = spaces.Box(
            np.float32([self.action_limits[0]]), np.float32([self.action_limits[1]]), dtype=np.float32
        )
        self.observation_names = BASE_NAMES + (CMG_NAMES if self.is_cmg else ())
        lo, hi = self._observation_bounds()
        self.observation_space = spaces.Box(lo, hi, dtype=np.float32)
        self._lo, self._hi = lo.astype(np.float64), hi.astype(np.float64)

        # state, inputs, accumulators and episode scalars are views of one buffer, so that
        # ``info`` is built from a single ``tolist`` (a step costs microseconds; see BENCHMARKS)
        self._W = np.zeros(4 + K.A_SIZE + K.O_SIZE + EK.S_SIZE)
        self._y = np.zeros(4)  # gait plant: leg state [φ3, φ2, φ̇3, φ̇2] (gait_kernel)
        self._bind_views()
        self._A[:] = K.new_inputs()
        self._start_cache: dict[float, np.ndarray] = {}
        self._normals = np.zeros((128, 4))
        self._zero_normals = np.zeros(4)
        self._obs = np.zeros(len(self.observation_names), dtype=np.float32)
        self._P = cgb_array(self.cgb, self.slope_rad)
        self._started = False
        self._bind()

    # ------------------------------------------------------------------------------ arguments
    def _check_gait_plant_options(self) -> None:
        """The gait plant is a single right swing driven by a torque source: the options that need
        the CGB's own dynamics (CMG gimbal state, multi-step walking, slope, CGB disturbances and
        parameter draws) raise instead of being silently ignored."""
        if self.actuator.kind != "torque":
            raise ValueError("plant='gait' supports actuator='torque' only (the CMG model runs on the CGB plant)")
        if self.n_steps != 1:
            raise ValueError("plant='gait' is a single recorded swing: n_steps must be 1")
        if self.slope_rad != 0.0:
            raise ValueError("plant='gait' walks on the recorded (level) ground: slope_rad must be 0")
        if self.disturbance is not None:
            raise ValueError("plant='gait' has no disturbance model: disturbance must be None")
        if "params" in self.randomize:
            raise ValueError("plant='gait': randomize['params'] draws CGB parameters, which this plant does not use")
        if self.t_max > GAIT_T_MAX:
            raise ValueError(
                f"plant='gait': t_max must be at most {GAIT_T_MAX} s (the prescribed-input table), got {self.t_max}"
            )
        if self.substeps * 0.001 < self.dt - 1e-12:
            raise ValueError(
                "plant='gait' integrates with substeps of at most 1 ms (its input table): "
                f"substeps must be >= dt / 1 ms = {math.ceil(self.dt / 0.001 - 1e-9)}"
            )

    @staticmethod
    def _limits(torque_limits: Sequence[float]) -> tuple[float, float]:
        try:
            lo, hi = (float(v) for v in torque_limits)
        except (TypeError, ValueError):
            raise ValueError(f"torque_limits must be two numbers (low, high) in N·m, got {torque_limits!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and -50.0 <= lo < hi <= 50.0):
            raise ValueError(f"torque_limits must satisfy -50 <= low < high <= 50 N·m, got {torque_limits!r}")
        return lo, hi

    @staticmethod
    def _parse_noise(noise: str | Mapping[str, float] | NoiseSpec) -> NoiseSpec:
        if isinstance(noise, NoiseSpec):
            spec = noise
        elif isinstance(noise, str):
            if noise not in NOISE_PRESETS:
                raise ValueError(f"noise must be one of {sorted(NOISE_PRESETS)} or a mapping, got {noise!r}")
            spec = NOISE_PRESETS[noise]
        elif isinstance(noise, Mapping):
            unknown = sorted(set(noise) - {"angle_std_rad", "rate_std_rad_s"})
            if unknown:
                raise ValueError(f"noise: unknown key(s) {unknown}; valid: angle_std_rad, rate_std_rad_s")
            spec = NoiseSpec(**{k: _number(f"noise['{k}']", v, 0.0, 10.0) for k, v in noise.items()})
        else:
            raise TypeError(f"noise must be a preset name or a mapping, got {noise!r}")
        if spec.torque_std_nm:
            raise ValueError("noise: MedSwing-v0 has no torque measurement (torque_std_nm must be 0)")
        return spec

    def _parse_disturbance(self, d: Mapping[str, Any] | None) -> tuple[float, float, float, float] | None:
        if d is None:
            return None
        if not isinstance(d, Mapping):
            raise TypeError(f"disturbance must be a mapping or None, got {d!r}")
        unknown = sorted(set(d) - {"segment", "amplitude", "onset_s", "duration_s"})
        if unknown:
            raise ValueError(f"disturbance: unknown key(s) {unknown}; valid: segment, amplitude, onset_s, duration_s")
        seg = d.get("segment", "swing_leg")
        if seg not in DISTURBANCE_SEGMENTS:
            raise ValueError(f"disturbance['segment'] must be one of {sorted(DISTURBANCE_SEGMENTS)}, got {seg!r}")
        amp = _number("disturbance['amplitude']", d.get("amplitude", 0.0), -500.0, 500.0)
        onset = _number("disturbance['onset_s']", d.get("onset_s", 0.0), 0.0, 10.0)
        duration = _number("disturbance['duration_s']", d.get("duration_s", 0.01), 0.0, 10.0, low_open=True)
        h = self.dt / self.substeps
        for name, v in (("onset_s", onset), ("duration_s", duration)):
            if abs(v / h - round(v / h)) > 1e-6:
                raise ValueError(f"disturbance['{name}'] = {v} s must be a multiple of the substep dt/substeps = {h} s")
        return DISTURBANCE_SEGMENTS[seg], amp, onset, onset + duration

    def _parse_randomize(self, r: Mapping[str, Any] | None) -> dict[str, Any]:
        if r is None:
            return {}
        if not isinstance(r, Mapping):
            raise TypeError(f"randomize must be a mapping or None, got {r!r}")
        unknown = sorted(set(r) - set(RANDOMIZE_KEYS))
        if unknown:
            raise ValueError(f"randomize: unknown key(s) {unknown}; valid: {', '.join(RANDOMIZE_KEYS)}")
        out: dict[str, Any] = {}
        init = r.get("initial_state", False)
        if init is True:
            out["initial_state"] = INITIAL_STATE_STD
        elif init not in (False, None):
            try:
                sa, sr = (float(v) for v in init)
            except (TypeError, ValueError):
                raise ValueError(f"randomize['initial_state'] must be a bool or (σ_θ, σ_θ̇), got {init!r}") from None
            out["initial_state"] = (
                _number("randomize['initial_state'][0]", sa, 0.0, 0.5),
                _number("randomize['initial_state'][1]", sr, 0.0, 5.0),
            )
        if r.get("z_ref_range") is not None:
            try:
                lo, hi = (float(v) for v in r["z_ref_range"])
            except (TypeError, ValueError):
                raise ValueError(
                    f"randomize['z_ref_range'] must be (low, high) in m, got {r['z_ref_range']!r}"
                ) from None
            L2 = 2.0 * self.cgb.leg_length_m
            if not (0.0 < lo <= hi <= L2):
                raise ValueError(
                    f"randomize['z_ref_range'] must satisfy 0 < low <= high <= 2L, got {r['z_ref_range']!r}"
                )
            out["z_ref_range"] = (lo, hi)
        params = r.get("params", False)
        if not isinstance(params, bool):
            raise TypeError(f"randomize['params'] must be true or false, got {params!r}")
        if params:
            out["params"] = table1_bounds(load_cgb("kreuk2021_initial_guess"))
        return out

    def _observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        L = self.cgb.leg_length_m
        t_hi = self.t_max * self.n_steps + self.dt
        tl_lo, tl_hi = self.torque_limits
        lo = [
            -math.pi,
            -math.pi,
            -200.0,
            -200.0,
            -2 * L,
            0.0,
            0.0,
            0.0,
            0.0,
            min(tl_lo, -50.0 if self.is_cmg else tl_lo),
        ]
        hi = [
            math.pi,
            math.pi,
            200.0,
            200.0,
            2 * L,
            2 * L,
            t_hi,
            t_hi / self.swing.duration_s,
            1.0,
            max(tl_hi, 50.0 if self.is_cmg else tl_hi),
        ]
        if self.is_cmg:
            lo += [-1000.0, 0.0]
            hi += [1000.0, 2.0 * self.actuator.h_max]
        return np.array(lo, dtype=np.float32), np.array(hi, dtype=np.float32)

    def describe(self) -> MedEnvDescription:
        """The environment's description for controllers (nominal model, no simulator state)."""
        return MedEnvDescription(
            observation_names=self.observation_names,
            dt=self.dt,
            torque_limits=self.torque_limits,
            actuator=self.actuator,
            cgb=self.model_cgb,
            z_ref=float(self._S[EK.S_Z_REF]) if self._started else self.z_ref,
            c_hip_m=self.swing.c_hip_m,
            gait=self.swing.gait,
            swing_duration_s=self.swing.duration_s,
            reward_weights=self.reward_weights,
            reward_scale=self.reward_scale,
            noise=self.noise,
            action_space=self.action_space,
            plant=self.plant_kind,
        )

    # ------------------------------------------------------------------------------ compiled calls
    def _bind_views(self) -> None:
        W, a, o = self._W, 4 + K.A_SIZE, 4 + K.A_SIZE + K.O_SIZE
        self._x, self._A, self._out, self._S = W[:4], W[4:a], W[a:o], W[o:]
        self._i_time, self._i_out, self._i_s, self._i_gamma = 4 + K.A_TIME, a, o, 4 + K.A_GAMMA

    def _bind(self) -> None:
        if self._gait:
            gp = self.gait_plant
            self._step = entry_point(
                GK.env_step,
                (
                    0.0,
                    self._y,
                    self._x,
                    gp.P,
                    self._G,
                    gp.T,
                    self._A,
                    self._out,
                    self._S,
                    self._zero_normals,
                    self._lo,
                    self._hi,
                    self._obs,
                ),
            )
        self._observe = entry_point(
            EK.observe, (self._x, 0.0, self._S, self._zero_normals, self._lo, self._hi, self._obs)
        )
        if not self._gait:
            self._step = entry_point(
                EK.env_step,
                (0.0, self._x, self._P, self._A, self._out, self._S, self._zero_normals, self._lo, self._hi, self._obs),
            )

    def render(self):
        """``rgb_array``: the walker, the target distance and the MED torque (uint8, H × W × 3)."""
        if self.render_mode != "rgb_array":
            return None
        if not self._started:
            raise RuntimeError("call reset() before render()")
        from exo_env.med.render import MedRenderer

        if self._renderer is None:
            self._renderer = MedRenderer()
        S = self._S
        return self._renderer.draw(
            self._x,
            float(S[EK.S_L]),
            self.plant_cgb.a_m,
            float(S[EK.S_Z_REF]),
            float(S[EK.S_U]),
            max(abs(v) for v in self.torque_limits),
            float(self._A[K.A_TIME]),
            bool(S[EK.S_XP] > 0.5),
        )

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_step"] = state["_observe"] = None  # compiled entry points; re-bound after unpickling
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_views()  # views do not survive pickling: cut them again from the buffer
        self._bind()

    # ------------------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        options = dict(options or {})
        unknown = sorted(set(options) - {"z_ref", "start_phase", "state", "gimbal_angle"})
        if unknown:
            raise ValueError(f"reset options: unknown key(s) {unknown}; valid: z_ref, start_phase, state, gimbal_angle")
        gamma0 = self.actuator.gimbal_angle0_rad if self.is_cmg else 0.0
        if "gimbal_angle" in options:
            if not self.is_cmg:
                raise ValueError("options['gimbal_angle'] applies to the CMG actuator (actuator='cmg')")
            gamma0 = _number("options['gimbal_angle']", options["gimbal_angle"], -math.pi, math.pi)
        phase = self.start_phase
        if "start_phase" in options:
            phase = _number("options['start_phase']", options["start_phase"], 0.0, 1.0)
            if phase >= 1.0:
                raise ValueError(f"options['start_phase'] must lie in [0, 1), got {phase!r}")
        rz = self.randomize
        z_ref = self.z_ref
        if "z_ref_range" in rz:
            z_ref = float(rng.uniform(*rz["z_ref_range"]))
        if "z_ref" in options:
            z_ref = _number("options['z_ref']", options["z_ref"], 0.0, 2.0 * self.cgb.leg_length_m, low_open=True)
        self.plant_cgb = self.cgb
        if "params" in rz:
            self.plant_cgb = self._draw_params(rng, rz["params"])
            self._P[:] = cgb_array(self.plant_cgb, self.slope_rad)
        if self._gait:
            if options.get("state") is not None:
                raise ValueError("options['state'] (a CGB state) does not apply to plant='gait'; use start_phase")
            return self._reset_gait(rng, phase, z_ref)
        if phase not in self._start_cache:
            if len(self._start_cache) > 64:
                self._start_cache.clear()
            self._start_cache[phase] = self.swing.state_at(phase)
        x = self._start_cache[phase]
        if options.get("state") is not None:
            x = np.array(options["state"], dtype=np.float64).reshape(-1)
            if (
                x.shape != (4,)
                or not np.all(np.isfinite(x))
                or np.any(np.abs(x[:2]) >= math.pi / 2)
                or np.any(np.abs(x[2:]) > K.MAX_RATE)
            ):
                raise ValueError(
                    "options['state'] must be a finite CGB state [θ1, θ2, θ̇1, θ̇2] with |θ| < π/2 rad "
                    f"and |θ̇| <= {K.MAX_RATE} rad/s, got {options['state']!r}"
                )
        if "initial_state" in rz:
            sa, sr = rz["initial_state"]
            x = x + rng.standard_normal(4) * np.array([sa, sa, sr, sr])
        self._x[:] = x
        A = self._A
        A[:] = 0.0
        A[K.A_W2] = -1.0  # the MED on the swing leg (Eq. 26)
        act = self.actuator
        A[K.A_KIND] = K.KIND_CMG if self.is_cmg else K.KIND_TORQUE
        A[K.A_HMAX] = act.h_max
        A[K.A_GAMMA] = gamma0
        A[K.A_SNEG] = float(x[0] + x[1] < 0.0)
        if self.disturbance is not None:
            A[K.A_DIST_KIND], A[K.A_DIST_AMP], A[K.A_DIST_ON], A[K.A_DIST_OFF] = self.disturbance
        self._out[:] = 0.0
        S = self._S
        S[:] = 0.0
        S[EK.S_Z_REF], S[EK.S_T_SWING], S[EK.S_DURATION] = z_ref, phase * self.swing.duration_s, self.swing.duration_s
        S[EK.S_XP], S[EK.S_HMAX], S[EK.S_CMG] = 1.0, act.h_max, float(self.is_cmg)
        S[EK.S_L] = self.plant_cgb.leg_length_m
        S[EK.S_ANGLE_STD], S[EK.S_RATE_STD] = self.noise.angle_std_rad, self.noise.rate_std_rad_s
        S[EK.S_QZ] = self.reward_scale * self.reward_weights[0]
        S[EK.S_QU] = self.reward_scale * self.reward_weights[1]
        S[EK.S_DT], S[EK.S_H], S[EK.S_NSTEPS], S[EK.S_TMAX] = self.dt, self.dt / self.substeps, self.n_steps, self.t_max
        self._noisy = self.noise.angle_std_rad > 0 or self.noise.rate_std_rad_s > 0
        self._k_normal = len(self._normals)
        self._done = False
        self._started = True
        self._gamma_rate = 0.0
        obs = np.empty(len(self.observation_names), dtype=np.float32)
        self._observe(self._x, float(A[K.A_GAMMA]), S, self._next_normals(), self._lo, self._hi, obs)
        return obs, self._info(False)

    def _reset_gait(self, rng: np.random.Generator, phase: float, z_ref: float):
        gp = self.gait_plant
        t0 = phase * self.swing.duration_s
        y = gp.reference_state(t0)
        if "initial_state" in self.randomize:
            sa, sr = self.randomize["initial_state"]
            y = y + rng.standard_normal(4) * np.array([sa, sa, sr, sr])
        self._y[:] = y
        self._G[:] = gp.g_array(self.med_segment, t0)
        A = self._A
        A[:] = 0.0
        A[K.A_KIND] = K.KIND_TORQUE
        self._out[:] = 0.0
        if not GK.cgb_state(self._y, 0.0, gp.P, self._G, gp.T, self._x):
            raise ValueError("the start state puts the swing ankle beyond the CGB leg length (Eqs. 4-5)")
        S = self._S
        S[:] = 0.0
        S[EK.S_Z_REF], S[EK.S_T_SWING], S[EK.S_DURATION] = z_ref, t0, self.swing.duration_s
        S[EK.S_XP], S[EK.S_L] = 1.0, self.swing.leg_length_m
        S[EK.S_ANGLE_STD], S[EK.S_RATE_STD] = self.noise.angle_std_rad, self.noise.rate_std_rad_s
        S[EK.S_QZ] = self.reward_scale * self.reward_weights[0]
        S[EK.S_QU] = self.reward_scale * self.reward_weights[1]
        S[EK.S_DT], S[EK.S_H], S[EK.S_NSTEPS], S[EK.S_TMAX] = self.dt, self.dt / self.substeps, 1, self.t_max
        self._noisy = self.noise.angle_std_rad > 0 or self.noise.rate_std_rad_s > 0
        self._k_normal = len(self._normals)
        self._done = False
        self._started = True
        self._gamma_rate = 0.0
        obs = np.empty(len(self.observation_names), dtype=np.float32)
        self._observe(self._x, 0.0, S, self._next_normals(), self._lo, self._hi, obs)
        return obs, self._info(False)

    def _draw_params(self, rng: np.random.Generator, bounds: dict[str, tuple[float, float]]) -> CgbParams:
        """CGB parameters uniform within Table I bounds, with the total mass 2m + m_H kept at the
        nominal's (the mass scale is not identifiable, docs/MODEL-MED.md §9): the ratio m_H/m is drawn
        within the bounds' ratio range."""
        (mlo, mhi), (hlo, hhi) = bounds["leg_mass_kg"], bounds["hip_mass_kg"]
        ratio = rng.uniform(hlo / mhi, hhi / mlo)
        total = self.cgb.total_mass_kg
        m = total / (2.0 + ratio)
        a = rng.uniform(*bounds["a_m"])
        a = min(a, 0.95 * self.cgb.leg_length_m)
        return self.cgb.replace(
            leg_mass_kg=m,
            hip_mass_kg=total - 2.0 * m,
            a_m=a,
            phi1_rad=rng.uniform(*bounds["phi1_rad"]),
            phi2_rad=rng.uniform(*bounds["phi2_rad"]),
        )

    def _next_normals(self) -> np.ndarray:
        if not self._noisy:
            return self._zero_normals
        if self._k_normal >= len(self._normals):
            # drawn in blocks (reproducible by seed; cheaper than a draw per step)
            self._normals[:] = self.np_random.standard_normal(self._normals.shape)
            self._k_normal = 0
        self._k_normal += 1
        return self._normals[self._k_normal - 1]

    def step(self, action):
        if self._done or not self._started:
            raise RuntimeError(
                "call reset() before step()" if not self._started else "the episode has ended; call reset()"
            )
        if type(action) is np.ndarray and action.shape == (1,):
            v = float(action[0])
        else:
            a = np.asarray(action, dtype=np.float64)
            if a.size != 1:
                raise ValueError(
                    f"action must hold one number (MED {'gimbal rate' if self.is_cmg else 'torque'}), got {action!r}"
                )
            v = float(a.reshape(-1)[0])
        if not math.isfinite(v):
            raise ValueError(f"action must be finite, got {action!r}")
        lo, hi = self.action_limits
        clipped = v < lo or v > hi
        if clipped:
            v = lo if v < lo else hi
        self._gamma_rate = v if self.is_cmg else 0.0
        obs = np.empty(len(self.observation_names), dtype=np.float32)
        if self._gait:
            gp = self.gait_plant
            reason = self._step(
                v,
                self._y,
                self._x,
                gp.P,
                self._G,
                gp.T,
                self._A,
                self._out,
                self._S,
                self._next_normals(),
                self._lo,
                self._hi,
                obs,
            )
        else:
            reason = self._step(
                v, self._x, self._P, self._A, self._out, self._S, self._next_normals(), self._lo, self._hi, obs
            )
        S = self._S
        self._done = terminated = reason != EK.R_RUNNING
        return obs, float(S[EK.S_REWARD]), terminated, False, self._info(clipped)

    def _info(self, clipped: bool) -> dict[str, Any]:
        w = self._W.tolist()
        io, i_s = self._i_out, self._i_s
        n_hs = int(w[i_s + EK.S_NSTRIKES])
        info = {
            "t": w[self._i_time],
            "x": self._x.copy(),
            "z": w[i_s + EK.S_L] * (math.sin(w[0]) - math.sin(w[1])),
            "z_ref": w[i_s + EK.S_Z_REF],
            "torque": w[i_s + EK.S_U],
            "momentum_used": w[io + K.O_IMPULSE],
            "torque_sq_integral": w[io + K.O_TORQUE_SQ],
            "med_work": w[io + K.O_WORK],
            "heel_strike": w[i_s + EK.S_HS] > 0.5,
            "n_heel_strikes": n_hs,
            "terminated_by": EK.REASONS[int(w[i_s + EK.S_REASON])],
            "action_clipped": clipped,
        }
        if n_hs > 0:
            info["z_hs"] = w[i_s + EK.S_ZHS]
            info["t_hs"] = w[i_s + EK.S_THS]
        if self._gait:  # the foot is modelled: the toe's clearance above its stance height
            info["toe_clearance"] = toe_clearance(self.gait_plant, self._y, w[i_s + EK.S_T_SWING], self._G)
        if self.is_cmg:
            g = w[self._i_gamma]
            info["gimbal_angle"] = g
            info["gimbal_rate"] = self._gamma_rate
            info["momentum_remaining"] = self.actuator.h_max * (1.0 - math.sin(g))
            info["singular"] = abs(math.cos(g)) < self.actuator.singular_cos
        return info
