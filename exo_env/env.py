"""KneeExo-v0: valve-level control of a digital-hydraulic knee exoskeleton on real gait data."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from exo_env import env_kernel as EK
from exo_env.checks import integer_in, is_real, real_in
from exo_env.gait import GaitCycle, load_gait
from exo_env.gait.cycle import GAIT_DIR
from exo_env.plant import kernel as K
from exo_env.plant.contact import ContactParams, gait_contact_config
from exo_env.plant.hydraulics import ForceLevels, HydraulicParams
from exo_env.plant.jit import entry_point
from exo_env.plant.leg import LegParams, leg_params_of_gait
from exo_env.plant.plant import GRF_MODES, IntegratorSettings, Plant
from exo_env.plant.trajectory import build_gait_table, gait_table_builder
from exo_env.plant.transmission import TransmissionParams
from exo_env.randomization import Randomization
from exo_env.sensors import NoiseSpec, SensorModel, parse_noise, parse_sensors
from exo_env.snapshot import EnvState, check_config, freeze

DEFAULT_GAIT = "opensim_subject01"
# the random bit generators a snapshot may name (numpy's own)
_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")
MAX_CYCLES = 1000  # gait cycles per episode (about 20 minutes of walking)
MAX_REWARD_WEIGHT = 1e6  # each W_i: far above the defaults (10, 1, 0.75), far below float overflow


def _reward_weights(weights: Any) -> tuple[float, ...]:
    """(W1, W2, W3[, W4]) as floats; anything but a sequence of 3 or 4 numbers in
    [0, MAX_REWARD_WEIGHT] (a string is not a sequence of numbers) is an error."""
    ok = isinstance(weights, (Sequence, np.ndarray)) and not isinstance(weights, (str, bytes))
    items = list(weights) if ok else []
    if (
        not ok
        or len(items) not in (3, 4)
        or not all(is_real(x) and math.isfinite(float(x)) and 0.0 <= float(x) <= MAX_REWARD_WEIGHT for x in items)
    ):
        raise ValueError(
            f"reward_weights must be three or four numbers in [0, {MAX_REWARD_WEIGHT:g}] (W1, W2, W3[, W4]), "
            f"got {weights!r}"
        )
    return tuple(float(x) for x in items)


@dataclasses.dataclass(frozen=True)
class EnvDescription:
    """What a controller may know about an environment before it runs (no simulator state).

    Everything here is *nominal*: the configuration the environment was made with, not the
    parameters of the episode's plant (domain randomisation and parameter mismatch change the
    plant, never the description). A controller may know:

    * the observation layout (``observation_names``, ``preview_steps``), the control period
      ``dt`` [s] and the reward weights;
    * the actuator: ``n_rails``, the steady-state ``force_levels`` (forces [N] and valve
      commands), the ``hydraulics`` (rails, areas, dead volumes, valve dead time and ramp, fluid)
      and the ``transmission`` (guide-groove ratio dz1/dψ);
    * the wearer: the nominal ``leg`` (segment masses, inertias, lengths, knee friction), the
      recorded ``gait`` cycle it walks (prescribed thigh, knee point, foot and the reference
      shank motion, at the recorded cadence), the ground-reaction mode ``grf`` and, for
      ``grf="model"``, the nominal ``contact`` model;
    * the sensors: ``torque_sensor`` (is ``ext_torque`` measured), the ``noise`` standard
      deviations (with a rate differentiated from the angle, ``rate_std_rad_s`` is that rate's
      noise, ``SensorModel.rate_noise_std``) and the ``sensors`` model (encoder resolution and
      non-linearity, how the rate is obtained, the torque sensor's error ranges), as their data
      sheets give them; never the episode's drawn errors.

    From these a model-based controller can rebuild the nominal plant along the reference
    (``exo_env.plant.trajectory.build_gait_table(gait, leg)`` and the kernel's
    ``external_moments``). It never sees the simulator's state: only one observation per step.
    """

    observation_names: tuple[str, ...]
    dt: float
    n_rails: int
    force_levels: ForceLevels
    hydraulics: HydraulicParams
    transmission: TransmissionParams
    leg: LegParams
    torque_sensor: bool
    noise: NoiseSpec
    reward_weights: tuple[float, ...]
    preview_steps: int
    gait: GaitCycle | None = None
    grf: str = "model"
    contact: ContactParams | None = None
    sensors: SensorModel = SensorModel()  # the sensors' model beyond the white noise (their data sheets)
    env_id: str = "exo_env/KneeExo-v0"  # which environment this describes
    action_space: spaces.Space | None = None  # what act() returns: 4 valve commands (rail indices)

    def index(self, name: str) -> int:
        """Position of a named measurement in the observation vector."""
        return self.observation_names.index(name)


_WALKERS: dict[tuple, tuple[GaitCycle, LegParams, ContactParams | None]] = {}


def _library_walker(name: str, with_contact: bool) -> tuple[GaitCycle, LegParams, ContactParams | None]:
    """A shipped gait with its leg and contact model, read once per process (a vector env's
    sub-environments each sample from the same few walkers; none of the three is ever mutated).
    The key holds the files' modification times, so an edited file is read again."""
    files = [GAIT_DIR / f"{name}.csv", GAIT_DIR / f"{name}.json"]
    key = (name, with_contact, *(f.stat().st_mtime_ns if f.is_file() else 0 for f in files))
    if key not in _WALKERS:
        g = load_gait(name)
        c = ContactParams.load(gait_contact_config(g)) if with_contact else None
        _WALKERS[key] = (g, leg_params_of_gait(g), c)
    return _WALKERS[key]


def _action_vector(action: Any, n_rails: int) -> np.ndarray:
    """``action`` as a fresh contiguous int64 vector (the type the compiled step expects).

    Integer arrays pass straight through (the rail range is checked by the compiled step);
    floats must be integral rail indices; anything else (strings, complex numbers, None,
    integers beyond int64) is a ``ValueError`` naming the action."""
    try:
        a = np.asarray(action)
        if a.ndim == 1 and a.dtype.kind in "iub":
            return np.array(a, dtype=np.int64)
        if a.ndim == 1 and a.dtype.kind in "fO":
            x = a.astype(np.float64)  # object arrays: Python ints of any size become floats
            if np.all((x >= 0) & (x <= n_rails - 1) & (np.mod(x, 1) == 0)):
                return x.astype(np.int64)
    except (TypeError, ValueError, OverflowError):
        pass
    raise ValueError(f"action must be a vector of 4 integer rail indices in [0, {n_rails - 1}], got {action!r}")


class KneeExoEnv(gym.Env):
    """
    ## Description

    A knee exoskeleton driven by two hydraulic cylinders that act as one four-chamber cylinder
    (chambers A, B, C, D). Each chamber is switched by ON/OFF valves between pressure rails
    (200 bar and 1 atm by default), so the actuator has ``n_rails**4`` discrete force levels
    (16 with two rails; with more rails several commands share a force, and ``n_force_switches``
    counts changes of force, not of command). The cylinders act on the knee through guide grooves whose ratio
    dz1/dψ depends on the knee angle. The wearer's thigh, knee point and foot follow a real
    gait recording; the shank angle φ2 is simulated from the foot–shank dynamics under the
    actuator torque, knee friction, gravity and the ground reaction force. The task is to
    track the recorded shank angle with little switching and little supply energy.

    Physics per control period (``dt``, default 10 ms): valve dead time (2 ms) and ramp (1 ms),
    stiff chamber-pressure dynamics with a pressure-dependent bulk modulus, orifice flows,
    transmission, leg dynamics and ground contact, integrated with implicit pressure sub-steps
    (see ``exo_env.plant``).

    ## Action Space

    ``MultiDiscrete([n_rails] * 4)``: the rail each chamber A, B, C, D is connected to
    (0 = lowest pressure, ``n_rails - 1`` = highest). ``ForceLevelActions`` offers
    ``Discrete(n_rails**4)`` over the force levels sorted by steady-state force instead.

    ## Observation Space

    A flat ``Box`` (float32) of what a real controller has: measured signals with their noise,
    the gait reference, the *nominal* model and its own last command; nothing computed from the
    true plant state or the true (perturbed) parameters. Names in
    ``env.unwrapped.observation_names`` (and ``describe()``), units SI:

    | name | source: how it is formed | unit |
    |---|---|---|
    | shank_angle | angle sensor: φ2 + noise (``sensors``: encoder rounding, non-linearity) | rad |
    | shank_rate | rate sensor: φ̇2 + noise, or the differentiated measured angle (``sensors``) | rad/s |
    | shank_angle_ref, shank_rate_ref, shank_accel_ref | gait reference φ2*, φ̇2*, φ̈2* now | rad, rad/s, rad/s² |
    | shank_angle_ref_pK, shank_rate_ref_pK | gait reference K periods ahead (K = 1..preview_steps) | rad, rad/s |
    | knee_torque_ref_pK | with ``preview_torque``: M_req K periods ahead (after shank_rate_ref_pK) | N·m |
    | knee_torque_ref | M_req: inverse dynamics of the reference with the *nominal* leg (+ = extension) | N·m |
    | knee_angle | measured knee angle ψ = π + φ2,meas − φ3 (180° = straight; φ3 from the gait) | rad |
    | knee_rate, knee_rate_ref | measured knee rate φ̇2,meas − φ̇3 and its reference | rad/s |
    | foot_angle | foot angle φ1 (toe → ankle direction; prescribed by the gait) | rad |
    | transmission_ratio | nominal dz1/dψ at the *measured* knee angle | m/rad |
    | ext_torque | torque sensor: M_ext + noise (``sensors``: gain, offset, drift); 0 without one | N·m |
    | torque_sensor | 1 if ext_torque is measured, else 0 | - |
    | valve_a … valve_d | the controller's previous valve command (rail index) | - |
    | phase_sin, phase_cos | gait phase φ as sin 2πφ, cos 2πφ (φ = 0 at heel strike; the clock) | - |

    docs/MODEL.md §12 gives the provenance of each entry and the sensor models' data sheets.

    ## Rewards

    The negative stage cost of the thesis's MPC (Eq. 4.27), in the units the thesis reports:
    ``r = -(W1 e_φ² + W2 e_φ̇² + W3 E_sh)`` with e_φ the true shank-angle error in degrees,
    e_φ̇ the rate error in rad/s and E_sh the switching loss of the command change in J
    (Eq. 4.17); defaults W = (10, 1, 0.75). A fourth weight W4 [1/J] adds ``-W4 ΔE_in``, the
    net supply energy drawn from the supply rails (every rail above the tank) during the step
    (Eq. 3.4; recuperation counts negative), for training policies that save energy; default 0. No further scaling. On
    termination the episode's remaining steps are charged at the cost of the angle bound, so ending early never pays.

    ## Starting State

    On the reference at the start phase (heel strike, or a uniformly random phase with
    ``randomize={"random_phase": True}``), at rest relative to it, valves settled on the force
    level nearest the reference actuator force.

    ## Episode End

    Terminated when the true shank-angle error exceeds ``max_angle_error_deg`` (default 20°),
    when the pistons reach the end of their stroke, when the state becomes non-finite, or when
    it runs away (a shank rate beyond 100 rad/s or a chamber pressure beyond 2000 bar; only
    extreme parameters get there); ``info["terminated_by"]`` says which. Truncated after
    ``n_cycles`` gait cycles (the registration adds no step limit of its own).

    Nothing non-finite leaves the environment: every observation is clipped into the
    observation space, an entry that would be NaN keeps its last value (likewise the ``info``
    numbers), and a non-finite or runaway step's reward is the finite charge of the whole
    episode, ``-n_steps W1 max_angle_error_deg²``.

    ## State snapshot

    ``state = env.unwrapped.get_state()`` copies the episode's whole state (plant state, valve
    command history for the dead time, contact memory, energy integrals, counters, work arrays,
    pre-drawn noise and the random generator's state) into an ``exo_env.snapshot.EnvState``
    holding only numpy arrays and plain values; ``env.unwrapped.set_state(state)`` restores it,
    and stepping then reproduces observations, rewards and infos bit for bit. Snapshots pickle
    and restore into any environment built with the same configuration (also one never reset);
    one from another configuration raises ``SnapshotMismatchError`` naming what differs. For
    planning and tree search over the true simulator (``exo best-found`` uses it).

    ## Arguments

    ``gymnasium.make("exo_env/KneeExo-v0", gait=..., ...)``:

    * ``gait``: a shipped gait name (``data/gait/NAME.csv``) or a path to a gait CSV in the
      documented interchange format (default ``"opensim_subject01"``);
    * ``noise``: ``"none"``, ``"small"`` (default), ``"large"`` or a mapping
      ``{"angle_std_rad", "rate_std_rad_s", "torque_std_nm"}``;
    * ``torque_sensor``: whether ext_torque is measured (default True);
    * ``grf``: ``"model"`` (contact model, default), ``"data"`` (the recorded GRF) or ``"none"``;
    * ``n_cycles``: gait cycles per episode (default 1);
    * ``pressure_rails``: number of rails, equally spaced between the configured lowest and
      highest (default: as in the hydraulics configuration, 2);
    * ``dt``: control period in s (default 0.01); ``integrator``: step lengths of the fixed-step
      integrator (``exo_env.plant.plant.IntegratorSettings``; the defaults are validated
      against a stiff reference solver);
    * ``hydraulics``, ``transmission``, ``leg``, ``contact``: configuration names in
      ``configs/`` or paths to YAML files (defaults: ``default``, ``default``, the gait's
      subject, the gait's fitted contact model);
    * ``max_angle_error_deg``, ``preview_steps`` (2), ``reward_weights`` (W1, W2, W3[, W4]);
    * ``preview_torque``: the preview also gives the reference knee torque M_req at each of the
      ``preview_steps`` (``knee_torque_ref_pK`` after ``shank_rate_ref_pK``; default False);
    * ``sensors``: the sensors' model beyond the white noise, ``"ideal"`` (default, the
      thesis's), ``"realistic"`` (a 14-bit encoder, the rate by differentiation, a strain-gauge
      torque sensor with gain error, offset and drift; use it with ``noise="realistic"``) or a
      mapping of ``exo_env.sensors.SensorModel`` fields;
    * ``randomize``: domain randomisation for training (see ``exo_env.randomization``);
    * ``render_mode``: ``"rgb_array"`` draws the leg, the cylinders and their pressures.

    ## Version History

    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}
    # Randomised resets reuse what does not change: each gait's invariant table columns
    # (``trajectory.gait_table_builder``), the work arrays (refilled in place when the rebuilt
    # plant has the same sizes) and the compiled step's entry point. Switching it off (on an
    # instance, before its first reset) rebuilds all of it at every reset; the trajectories are
    # the same bit for bit (tests/test_reset_cache.py), only slower.
    _cache_resets: bool = True

    def __init__(
        self,
        gait: str | Path | GaitCycle = DEFAULT_GAIT,
        noise: str | Mapping[str, float] | NoiseSpec = "small",
        torque_sensor: bool = True,
        grf: str = "model",
        n_cycles: int = 1,
        pressure_rails: int | None = None,
        dt: float = 0.01,
        integrator: Mapping[str, float] | None = None,
        hydraulics: str | HydraulicParams = "default",
        transmission: str | TransmissionParams = "default",
        leg: str | LegParams | None = None,
        contact: str | ContactParams | None = None,
        max_angle_error_deg: float = 20.0,
        preview_steps: int = 2,
        preview_torque: bool = False,
        reward_weights: Sequence[float] = (10.0, 1.0, 0.75),
        randomize: Mapping[str, Any] | Randomization | None = None,
        sensors: str | Mapping[str, Any] | SensorModel | None = None,
        render_mode: str | None = None,
    ) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if not isinstance(grf, str) or grf not in GRF_MODES:
            raise ValueError(f"grf must be one of {sorted(GRF_MODES)}, got {grf!r}")
        if not isinstance(torque_sensor, (bool, np.bool_)):
            raise ValueError(f"torque_sensor must be True or False, got {torque_sensor!r}")
        self.n_cycles = integer_in("n_cycles", n_cycles, 1, MAX_CYCLES)
        self.preview_steps = integer_in("preview_steps", preview_steps, 0, 50)
        if not isinstance(preview_torque, (bool, np.bool_)):
            raise ValueError(f"preview_torque must be True or False, got {preview_torque!r}")
        self.preview_torque = bool(preview_torque)
        self.dt = real_in("dt", dt, 1e-4, 0.1, unit="s")
        self.max_angle_error_deg = real_in("max_angle_error_deg", max_angle_error_deg, 0.0, 180.0, low_open=True)
        w = _reward_weights(reward_weights)
        if contact is not None and grf != "model":
            raise ValueError(f"contact={contact!r} is only used with grf='model', got grf={grf!r}: drop one of them")
        if not isinstance(gait, (str, Path, GaitCycle)):
            raise ValueError(f"gait must be a shipped gait name, a path to a gait CSV or a GaitCycle, got {gait!r}")

        self.render_mode = render_mode
        self.gait_cycle = gait if isinstance(gait, GaitCycle) else load_gait(gait)
        self.noise = parse_noise(noise)
        self.sensors = parse_sensors(sensors)
        if self.sensors.rate_from_angle and self.noise.rate_std_rad_s > 0:
            raise ValueError(
                f"noise: 'rate_std_rad_s' must be 0 with sensors.rate_from_angle (the rate is the differentiated "
                f"angle, whose noise it carries), got {self.noise.rate_std_rad_s!r}"
            )
        self.torque_sensor = bool(torque_sensor)
        self.grf = grf
        self.integrator = IntegratorSettings.parse(integrator)
        self.reward_weights = w
        self.randomize = Randomization.parse(randomize)

        hyd = hydraulics if isinstance(hydraulics, HydraulicParams) else HydraulicParams.load(hydraulics)
        self.hydraulics = hyd if pressure_rails is None else hyd.with_rails(pressure_rails)
        self.transmission = (
            transmission if isinstance(transmission, TransmissionParams) else TransmissionParams.load(transmission)
        )
        self.nominal_leg = (
            leg
            if isinstance(leg, LegParams)
            else (LegParams.load(leg) if leg is not None else leg_params_of_gait(self.gait_cycle))
        )
        self.contact = self._resolve_contact(contact) if grf == "model" else None
        self._gait_choices = self._load_gait_choices(leg, contact)
        # the constructed gait, leg and contact (the configuration; sampled gaits replace them per episode)
        self._configured = (self.gait_cycle, self.nominal_leg, self.contact)
        self._build_plant(1.0, self.nominal_leg)
        self.nominal_levels = self.plant.levels  # the force levels of the configured (nominal) hydraulics
        self._gait_digest = hashlib.sha1(np.ascontiguousarray(self.plant.gait.table).tobytes()).hexdigest()

        n = self.hydraulics.n_rails
        self.action_space = spaces.MultiDiscrete([n] * 4)
        self.observation_names = self._observation_names()
        low, high = self._observation_bounds()
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)

        self._S: np.ndarray | None = None
        self._bound_plant: Plant | None = None
        self._renderer = None

    # ------------------------------------------------------------------------------ setup
    def _resolve_contact(self, contact: str | ContactParams | None) -> ContactParams:
        if isinstance(contact, ContactParams):
            return contact
        if contact is not None:
            return ContactParams.load(contact)
        return ContactParams.load(gait_contact_config(self.gait_cycle))

    def _load_gait_choices(self, leg: Any, contact: Any) -> list[tuple[GaitCycle, LegParams, ContactParams | None]]:
        """The (gait, leg, contact) of every gait of ``randomize.gaits`` (empty without it): the
        leg and the contact model belong to the gait, so an explicit ``leg`` or ``contact``
        cannot be combined with gait sampling."""
        names = self.randomize.gaits
        self.max_gait_samples = self.gait_cycle.n_samples  # the longest table an episode can have
        self.gait_index: int | None = None  # which of randomize.gaits the episode walks
        if names is None:
            return []
        for field, value in (("leg", leg), ("contact", contact)):
            if value is not None:
                raise ValueError(
                    f"{field}={value!r} cannot be combined with randomize.gaits: each sampled gait brings its own "
                    f"{field} (its sidecar's); drop one of them"
                )
        choices = [_library_walker(name, self.grf == "model") for name in names]
        self.max_gait_samples = max(self.gait_cycle.n_samples, *(g.n_samples for g, _, _ in choices))
        return choices

    def _use_gait(self, k: int) -> None:
        """Make gait k of ``randomize.gaits`` (with its leg and contact model) the nominal one."""
        self.gait_cycle, self.nominal_leg, self.contact = self._gait_choices[k]
        self.gait_index = k

    def _build_plant(
        self,
        time_scale: float,
        leg: LegParams,
        hydraulics: HydraulicParams | None = None,
        contact: ContactParams | None = None,
    ) -> None:
        """The episode's plant: the nominal one, or one with other leg, hydraulic or contact
        parameters (randomisation, model mismatch). ``describe()`` keeps reporting the nominal
        configuration whatever the plant is."""
        hydraulics = self.hydraulics if hydraulics is None else hydraulics
        contact = self.contact if contact is None else contact
        # the gait's invariant columns are computed once per gait (a reset that samples the gait,
        # cadence or leg rescales them; the table equals build_gait_table's bit for bit). The
        # table's only leg-dependent column, the reference knee torque M_req, is observed: it is
        # the *nominal* leg's inverse dynamics, so perturbed masses (model mismatch, domain
        # randomisation) never reach an observation; the plant itself simulates ``leg``.
        if self._cache_resets:
            table = gait_table_builder(self.gait_cycle).build(self.nominal_leg, time_scale)
        else:
            table = build_gait_table(self.gait_cycle, self.nominal_leg, time_scale)
        self.plant = Plant(
            table,
            hydraulics,
            self.transmission,
            leg,
            contact,
            self.grf,
            self.dt,
            self.integrator,
        )
        self._packed = EK.pack_plant(self.plant)
        self.leg = leg
        self.time_scale = time_scale
        self._initial_cache: dict = {}
        self.n_steps = max(1, int(round(self.n_cycles * table.period_s / self.dt)))

    def _observation_names(self) -> tuple[str, ...]:
        names = ["shank_angle", "shank_rate", "shank_angle_ref", "shank_rate_ref", "shank_accel_ref"]
        for k in range(1, self.preview_steps + 1):
            names += [f"shank_angle_ref_p{k}", f"shank_rate_ref_p{k}"]
            if self.preview_torque:
                names.append(f"knee_torque_ref_p{k}")
        names += ["knee_torque_ref", "knee_angle", "knee_rate", "knee_rate_ref", "foot_angle", "transmission_ratio"]
        names += ["ext_torque", "torque_sensor"]
        names += ["valve_a", "valve_b", "valve_c", "valve_d", "phase_sin", "phase_cos"]
        return tuple(names)

    def _observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Generous physical bounds; observations are clipped into them."""
        top = self.hydraulics.n_rails - 1
        by_name = {
            "shank_angle": (-2 * math.pi, 2 * math.pi),
            "shank_rate": (-100.0, 100.0),
            "shank_accel_ref": (-5000.0, 5000.0),
            "knee_torque_ref": (-2000.0, 2000.0),
            "knee_angle": (0.0, 2 * math.pi),
            "knee_rate": (-100.0, 100.0),
            "knee_rate_ref": (-100.0, 100.0),
            "foot_angle": (-2 * math.pi, 2 * math.pi),
            "transmission_ratio": (0.0, 1.0),
            "ext_torque": (-5000.0, 5000.0),
            "torque_sensor": (0.0, 1.0),
            "phase_sin": (-1.0, 1.0),
            "phase_cos": (-1.0, 1.0),
            **{f"valve_{c}": (0.0, float(top)) for c in "abcd"},
        }
        kind = {"angle": "shank_angle", "rate": "shank_rate"}
        bounds = []
        for name in self.observation_names:
            if name.startswith("shank_") and "_ref" in name and name != "shank_accel_ref":
                name = kind[name.split("_")[1]]
            elif name.startswith("knee_torque_ref_p"):
                name = "knee_torque_ref"
            bounds.append(by_name[name])
        low, high = np.array(bounds, dtype=np.float32).T
        return low, high

    def describe(self) -> EnvDescription:
        """The description a controller receives at reset (nominal model, no state)."""
        return EnvDescription(
            observation_names=self.observation_names,
            dt=self.dt,
            n_rails=self.hydraulics.n_rails,
            force_levels=self.nominal_levels,
            hydraulics=self.hydraulics,
            transmission=self.transmission,
            leg=self.nominal_leg,
            torque_sensor=self._torque_sensor_now(),
            noise=self._described_noise(),
            sensors=self.sensors,
            reward_weights=self.reward_weights,
            preview_steps=self.preview_steps,
            gait=self.gait_cycle,
            grf=self.grf,
            contact=self.contact,
            action_space=self.action_space,
        )

    def _torque_sensor_now(self) -> bool:
        return getattr(self, "_episode_torque_sensor", self.torque_sensor)

    def _noise_now(self) -> NoiseSpec:
        return getattr(self, "_episode_noise", self.noise)

    def _described_noise(self) -> NoiseSpec:
        """The episode's white noise, its rate entry that of the differentiated angle when the
        sensors differentiate it (what a controller's filter needs to know)."""
        noise = self._noise_now()
        if not self.sensors.rate_from_angle:
            return noise
        return dataclasses.replace(noise, rate_std_rad_s=self.sensors.rate_noise_std(noise, self.dt))

    # ------------------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        rz = self.randomize
        if rz.changes_plant:
            if self._gait_choices:
                self._use_gait(rz.sample_gait(rng))
            leg, hyd, contact = rz.sample_plant(rng, self.nominal_leg, self.hydraulics, self.contact)
            self._build_plant(rz.sample_time_scale(rng), leg, hyd, contact)
        self._episode_noise = rz.sample_noise(rng, self.noise)
        self._episode_torque_sensor = rz.sample_torque_sensor(rng, self.torque_sensor)
        period = self.plant.gait.period_s
        t0 = float(rng.uniform(0.0, period)) if rz.random_phase else 0.0
        if options and "phase" in options:
            phase = options["phase"]
            if not (is_real(phase) and 0.0 <= float(phase) < 1.0):  # NaN fails the comparison too
                raise ValueError(
                    f"options['phase'] must be a number in [0, 1) (a fraction of the cycle), got {phase!r}"
                )
            phase = float(phase)
            t0 = phase * period
        self._t0 = t0

        S, hist, out, command, level = self._initial_state(t0)
        if self._bound_plant is self.plant:
            self._restart_work_arrays(S, hist)
        elif self._cache_resets and self._S is not None and (self._S.shape, self._hist.shape) == (S.shape, hist.shape):
            self._refill_work_arrays(S, hist)  # a rebuilt plant of the same sizes (randomisation)
        else:
            self._allocate_work_arrays(S, hist)
        noise = self._noise_now()
        E = self._E
        E[EK.E_ANGLE_STD], E[EK.E_RATE_STD], E[EK.E_TORQUE_STD] = (
            noise.angle_std_rad,
            noise.rate_std_rad_s,
            noise.torque_std_nm,
        )
        E[EK.E_TORQUE_SENSOR] = float(self._torque_sensor_now())
        E[EK.E_W1], E[EK.E_W2], E[EK.E_W3] = self.reward_weights[:3]
        E[EK.E_W4] = self.reward_weights[3] if len(self.reward_weights) == 4 else 0.0
        E[EK.E_BOUND_DEG] = self.max_angle_error_deg
        E[EK.E_N_PREVIEW] = self.preview_steps
        E[EK.E_PREVIEW_TORQUE] = float(self.preview_torque)
        E[EK.E_N_STEPS] = self.n_steps
        self._draw_normals()
        self._set_sensor_errors(E, rng, t0)
        self._command[:] = command
        self._counters[EK.N_LEVEL] = level
        self._out[:] = out
        EK.measure(self._S, self._out, self._E, self._normals[0], self._R, self.dt, True)
        p = self.plant
        K.gait_sample(p.gait.table, t0, p.gait.period_s, self._row)
        EK.fill_observation(
            self._S,
            p.gait.table,
            p.gait.period_s,
            self.dt,
            self._row,
            self._out,
            self._command,
            self._E,
            self._R,
            self._bounds[0],
            self._bounds[1],
            self._obs,
            self._W[EK.W_AHEAD : EK.W_PLANT],
            p.T,
        )
        EK.fill_info(self._S, self._row, self._out, self._R, t0, self._info_buf)
        self._k_normal = 1
        return self._obs.copy(), self._info()

    def _set_sensor_errors(self, E: np.ndarray, rng: np.random.Generator, t0: float) -> None:
        """The sensor model's constants and the episode's draws of its errors into ``E`` (drawn
        after the noise block and only for a model that has them, so the ideal sensors' noise
        streams are those of a model without them)."""
        sm = self.sensors
        E[EK.E_ANGLE_RES], E[EK.E_INL_AMP] = sm.angle_resolution_rad, sm.angle_nonlinearity_rad
        E[EK.E_RATE_FROM_ANGLE] = 1.0 if sm.rate_from_angle else 0.0
        E[EK.E_RATE_ALPHA] = sm.rate_filter_alpha(self.dt)
        E[EK.E_T0] = t0
        E[EK.E_INL_PHASE] = E[EK.E_TQ_GAIN] = E[EK.E_TQ_OFFSET] = E[EK.E_TQ_DRIFT] = 0.0
        if sm.draws_per_episode:
            phase, gain, offset, drift = rng.uniform(-1.0, 1.0, 4)
            E[EK.E_INL_PHASE] = math.pi * (phase + 1.0)
            E[EK.E_TQ_GAIN] = sm.torque_gain_error * gain
            E[EK.E_TQ_OFFSET] = sm.torque_offset_nm * offset
            E[EK.E_TQ_DRIFT] = sm.torque_drift_nm_per_s * drift

    def _allocate_work_arrays(self, S: np.ndarray, hist: np.ndarray) -> None:
        """The step's state and work arrays for the current plant (they live as long as the
        plant; episodes refill them in place)."""
        self._S, self._hist = S.copy(), hist.copy()
        self._Z = np.zeros(EK.Z_SIZE, dtype=np.int64)
        self._W = np.zeros(EK.work_size(self.plant.n_rails))
        self._E = np.zeros(EK.E_SIZE)
        self._obs = self._initial_observation()
        self._bounds = np.stack([self.observation_space.low, self.observation_space.high])
        self._normals = np.empty((128, 3))
        self._bind_work_arrays()
        self._bound_plant = self.plant

    def _initial_observation(self) -> np.ndarray:
        """Zeros clipped into the observation space: the observation array is in the space from
        the start, so an entry that would be NaN keeps its last (finite) value."""
        return np.clip(
            np.zeros(len(self.observation_names), dtype=np.float32),
            self.observation_space.low,
            self.observation_space.high,
        )

    def _restart_work_arrays(self, S: np.ndarray, hist: np.ndarray) -> None:
        """A new episode on the bound plant: its initial state, and no result of the last
        episode (e.g. its switching loss) survives in the work arrays."""
        self._S[:], self._hist[:] = S, hist
        self._Z[:] = 0
        self._W[:] = 0.0

    def _refill_work_arrays(self, S: np.ndarray, hist: np.ndarray) -> None:
        """``_allocate_work_arrays`` in place, for a new plant whose arrays have the sizes of the
        last one: the same contents, in the same arrays (a vector environment's rows stay bound,
        and a randomised reset allocates nothing)."""
        self._restart_work_arrays(S, hist)
        self._E[:] = 0.0
        self._obs[:] = self._initial_observation()
        self._bind_work_arrays()  # the new plant's constants and gait table
        self._bound_plant = self.plant

    # ------------------------------------------------------------------------------ snapshot
    def _config_fingerprint(self) -> tuple[tuple[str, Any], ...]:
        """Everything that fixes how a state evolves, as plain values (see ``exo_env.snapshot``);
        computed once (the configuration does not change after construction)."""
        fp = self.__dict__.get("_config_fp")
        if fp is None:
            fp = self._config_fp = self._compute_config_fingerprint()
        return fp

    def _compute_config_fingerprint(self) -> tuple[tuple[str, Any], ...]:
        gait, leg, contact = self._configured
        return freeze(
            {
                "gait": [gait.name, self._gait_digest],
                "dt": self.dt,
                "rail_pressures_bar": list(self.hydraulics.rail_pressures_bar),
                "hydraulics": self.hydraulics.to_dict(),
                "transmission": self.transmission.to_dict(),
                "leg": leg.to_dict(),
                "contact": None if contact is None else contact.to_dict(),
                "grf": self.grf,
                "integrator": dataclasses.asdict(self.integrator),
                "n_cycles": self.n_cycles,
                "preview_steps": self.preview_steps,
                "preview_torque": self.preview_torque,
                "reward_weights": list(self.reward_weights),
                "max_angle_error_deg": self.max_angle_error_deg,
                "noise": dataclasses.asdict(self.noise),
                "torque_sensor": self.torque_sensor,
                "sensors": dataclasses.asdict(self.sensors),
                "randomize": dataclasses.asdict(self.randomize),
            }
        )

    def _plant_fingerprint(self) -> tuple[tuple[str, Any], ...]:
        """The episode plant's parameters (randomisation and model mismatch change them)."""
        cached = self.__dict__.get("_plant_fp")
        if cached is not None and cached[0] is self.plant:
            return cached[1]
        fp = freeze(
            {
                "time_scale": self.time_scale,
                "leg": self.plant.leg.to_dict(),
                "hydraulics": self.plant.hydraulics.to_dict(),
                "contact": None if self.grf != "model" else self.plant.contact.to_dict(),
                **({"gait": self.gait_cycle.name} if self._gait_choices else {}),
            }
        )
        self._plant_fp = (self.plant, fp)
        return fp

    def get_state(self) -> EnvState:
        """A snapshot of the episode: restoring it with :meth:`set_state` and stepping reproduces
        the same observations, rewards and infos bit for bit (noise included: the generator's
        state and the pre-drawn noise are part of it). Picklable; holds copies only."""
        if self._S is None:
            raise RuntimeError("get_state: call reset() before taking a snapshot")
        noise = self._noise_now()
        return EnvState(
            config=self._config_fingerprint(),
            plant=self._plant_fingerprint(),
            S=self._S.copy(),
            hist=self._hist.copy(),
            Z=self._Z.copy(),
            W=self._W.copy(),
            E=self._E.copy(),
            obs=self._obs.copy(),
            normals=self._normals.copy(),
            k_normal=int(self._k_normal),
            t0=float(self._t0),
            rng_state=copy.deepcopy(self.np_random.bit_generator.state),
            episode_noise=(noise.angle_std_rad, noise.rate_std_rad_s, noise.torque_std_nm),
            episode_torque_sensor=bool(self._torque_sensor_now()),
        )

    def set_state(self, state: EnvState) -> None:
        """Restore a snapshot of :meth:`get_state` (from this environment or from another one
        built with the same configuration, e.g. in another process); the environment need not
        have been reset. Raises ``SnapshotMismatchError`` for a snapshot of another configuration."""
        if not isinstance(state, EnvState):
            raise TypeError(f"set_state: expected an EnvState from get_state(), got {type(state).__name__}")
        check_config(state.config, self._config_fingerprint())
        plant = dict(state.plant)
        if self._S is None or state.plant != self._plant_fingerprint():
            leg = LegParams.from_mapping(dict(plant["leg"]), source="snapshot leg")
            hyd = HydraulicParams.from_mapping(dict(plant["hydraulics"]), source="snapshot hydraulics")
            contact = (
                None
                if plant["contact"] is None
                else ContactParams.from_mapping(dict(plant["contact"]), source="snapshot contact")
            )
            if self._gait_choices:  # the snapshot's episode walks one of the sampled gaits
                self._use_gait([g.name for g, _, _ in self._gait_choices].index(plant["gait"]))
            self._build_plant(float(plant["time_scale"]), leg, hyd, contact)
        shapes = (
            {
                "S": self._S,
                "hist": self._hist,
                "Z": self._Z,
                "W": self._W,
                "E": self._E,
                "obs": self._obs,
                "normals": self._normals,
            }
            if self._bound_plant is self.plant
            else None
        )
        if shapes is None or any(getattr(state, k).shape != a.shape for k, a in shapes.items()):
            self._allocate_work_arrays(state.S, state.hist)
        # in place: the compiled step's argument tuple (and a vector env's rows) keep their arrays
        for name in ("S", "hist", "Z", "W", "E", "obs", "normals"):
            getattr(self, f"_{name}")[...] = getattr(state, name)
        self._k_normal, self._t0 = int(state.k_normal), float(state.t0)
        kind = state.rng_state.get("bit_generator")
        if kind not in _BIT_GENERATORS:
            raise ValueError(
                f"set_state: unknown bit generator {kind!r} in the snapshot; expected one of {_BIT_GENERATORS}"
            )
        rng = np.random.Generator(getattr(np.random, kind)())
        rng.bit_generator.state = copy.deepcopy(state.rng_state)
        self._np_random = rng
        self._episode_noise = NoiseSpec(*state.episode_noise)
        self._episode_torque_sensor = bool(state.episode_torque_sensor)

    def _bind_work_arrays(self) -> None:
        """Named views into the compiled step's work arrays, and its argument tuple.

        ``exo_env.vector`` relies on these arrays (``_S``, ``_hist``, ``_Z``, ``_W``, ``_E``,
        ``_obs``, ``_normals``, ``_bounds``, ``_packed``) being refilled in place by ``reset``
        while the plant is unchanged; its bit-for-bit tests guard the contract."""
        Z, W, p = self._Z, self._W, self.plant
        self._command, self._counters = Z[EK.Z_CMD : EK.Z_CMD + 4], Z[EK.Z_COUNTERS :]
        self._out, self._R = W[EK.W_OUT : EK.W_OUT + K.O_SIZE], W[EK.W_R : EK.W_R + EK.R_SIZE]
        self._row = W[EK.W_ROW : EK.W_ROW + K.G_SIZE]
        self._info_buf = W[EK.W_INFO : EK.W_INFO + EK.INFO_SIZE]
        # everything the compiled step needs after (action, normals, k, t0), in its order
        self._step_args = (
            self._S,
            self._hist,
            Z,
            W,
            self._packed,
            self._E,
            p.gait.table,
            p.code_table,
            self._bounds,
            self._obs,
        )
        self._compiled_step = entry_point(
            EK.env_step,
            (np.zeros(4, dtype=np.int64), self._normals, 1, 0.0, *self._step_args),
            memo=self._cache_resets,
        )

    def _initial_state(self, t0: float) -> tuple:
        """State at t0 on the reference with the valves on the level nearest the reference force
        (cached per plant and start time: resets are frequent during training)."""
        key = (id(self.plant), t0)
        if key not in self._initial_cache:
            row = self.plant.gait.sample(t0)[0]
            _, ratio = K.transmission(math.pi + row[K.G_PHI2] - row[K.G_PHI3], self.plant.T)
            # the actuator force that would produce the reference torque (friction compensated),
            # both from the nominal leg: the initial command is observed, so it must not depend
            # on the episode's perturbed parameters
            friction = self.nominal_leg.knee_friction_nms
            f_ref = (row[K.G_MKNEE] + friction * (row[K.G_DPHI2] - row[K.G_DPHI3])) / ratio
            levels = self.plant.levels
            level = int(np.argmin(np.abs(levels.forces_n - f_ref)))
            command = levels.commands[level].astype(np.int64)
            S, hist = self.plant.new_state(t0, command)
            out = np.zeros(K.O_SIZE)
            self.plant.outputs(S, out)
            if len(self._initial_cache) > 64:
                self._initial_cache.clear()
            self._initial_cache[key] = (S, hist, out, command, np.int64(level))
        return self._initial_cache[key]

    def _draw_normals(self) -> None:
        """Measurement noise is drawn in blocks (reproducible: the same seed gives the same block)."""
        self._normals[:] = self.np_random.standard_normal(self._normals.shape)
        self._k_normal = 0

    def step(self, action):
        if self._S is None:
            raise RuntimeError("call reset() before step()")
        cmd = _action_vector(action, self.hydraulics.n_rails)
        if self._k_normal >= len(self._normals):
            self._draw_normals()
        if not self._compiled_step(cmd, self._normals, self._k_normal, self._t0, *self._step_args):
            raise ValueError(
                f"action must be 4 rail indices in [0, {self.hydraulics.n_rails - 1}], got {np.asarray(action)!r}"
            )
        self._k_normal += 1
        R = self._R
        terminated = bool(R[EK.R_TERMINATED] > 0.5)
        truncated = (not terminated) and int(self._counters[EK.N_STEPS]) >= self.n_steps
        info = self._info()
        info["terminated_by"] = EK.REASONS[int(R[EK.R_REASON])]
        return self._obs.copy(), float(R[EK.R_REWARD]), terminated, truncated, info

    def _info(self) -> dict[str, Any]:
        """The step's ``info`` (keys: ``EK.INFO_SCALARS``, vectors and counters), SI units.

        ``pressures`` [Pa] may exceed the highest rail: no relief valve is modelled, and a piston
        that drives oil back through an open valve needs a pressure drop to do so (measured
        bounds: docs/MODEL.md, "Chamber pressures above the highest rail")."""
        buf = self._info_buf
        info = dict(zip(EK.INFO_SCALARS, buf.tolist()))
        vectors = buf[len(EK.INFO_SCALARS) :].copy()
        c = self._counters
        info["pressures"] = vectors[:4]
        info["grf_force"] = vectors[4:6]
        info["valve_command"] = self._command.copy()
        info["force_level"] = int(c[EK.N_LEVEL])
        info["n_force_switches"] = int(c[EK.N_FORCE_SWITCHES])
        info["valve_switches"] = c[EK.N_VALVE : EK.N_VALVE + 4].copy()
        return info

    # ------------------------------------------------------------------------------ render
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._S is None:
            raise RuntimeError("call reset() before render()")
        from exo_env.render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.hydraulics)
        return self._renderer.draw(self, self._S, self._row, self._out)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_compiled_step"] = None  # a compiled entry point; re-bound after unpickling
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if self._S is not None:
            self._bind_work_arrays()  # views do not survive pickling: cut them again
