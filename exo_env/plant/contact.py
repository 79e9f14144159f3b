"""Ground-reaction force (GRF) model: spring–damper contacts at the toe and the ankle joint.

Model (docs/MODEL.md §5, thesis §3.2.4, Eq. 3.66–3.74), in the project frame (x forward, y up; the
treadmill belt moves backward, i.e. in -x, at ``v_belt >= 0``). For each contact point
i ∈ {toe G1, ankle G2} with position (x_i, y_i) and velocity (v_x,i, v_y,i):

* contact while ``y_i < y_i,thres``; otherwise ``F_x,i = F_y,i = 0`` and the point's contact
  memory is reset (Eq. 3.68–3.69);
* vertical (Eq. 3.66): ``F_y,i = k_y,i (y_i,thres - y_i) - c_y,i min(0, v_y,i)`` — the damper acts
  only while the point moves down;
* horizontal (Eq. 3.67): ``F_x,i = k_x,i (x_C,i - x_i) - c_x,i v_x,i``, with the anchor fixed to
  the belt from the first contact sample on (Eq. 3.70, mirrored: the thesis's belt moves in its
  +x, which is our -x): ``x_C,i(t) = x_C0,i - (t - t_C0,i) v_belt``, ``x_C0,i = x_i(t_C0,i)``.
  The spring force is zero at first contact.
  As in the thesis, the damper acts on the joint's treadmill-frame velocity v_x,i, not on its
  slip against the belt (v_x,i + v_belt): a foot riding on the belt (v_x,i = -v_belt) feels a
  forward force ``c_x,i v_belt``. That term is the model's only source of push-off force — a
  rigid foot does not move backward relative to the belt in late stance, so the anchored spring
  alone only brakes — and it is what lets the fitted model reproduce the measured propulsion
  (fitted to the shipped treadmill cycle, a slip-velocity damper leaves about three times the
  knee-moment error). With v_belt = 0 (overground) the two forms coincide.
* blending (Eq. 3.71–3.74): ``α = 0.5 + 0.5 tanh(a1 (x_H - x_G2 + a2))``. The thesis writes
  ``x_G2 - x_H + a2`` in its frame, whose x points against the walking direction; mirrored
  (x -> -x) it becomes the expression above. α -> 0 (ankle) while the ankle is ahead of the hip
  (early stance), α -> 1 (toe) once it is behind (late stance).
  ``F = (1 - α) F_ankle + α F_toe`` (both components); contact point (centre of pressure)
  ``x_C = (1 - α) x_G2 + α x_G1``, ``y_C = ground_y``.
* the ground cannot pull: ``F_y`` is clipped at 0. With the one-sided damper above and
  non-negative constants each point's ``F_y,i`` is already >= 0 inside the contact, so the clip
  is a guard that never changes a valid model's force (and keeps the force linear in the
  stiffnesses and dampings, which the identification in :mod:`contact_fit` relies on).
* moment of the GRF about the knee K: ``M_GRF = (x_C - x_K) F_y - (y_C - y_K) F_x`` (the cross
  product; the thesis's Eq. 3.75–3.76 are not dimensionally consistent).

Contact memory (simulator state, updated in place by :func:`contact_force`): a float64 array of
length 4, ``[toe_t0, toe_x0, ankle_t0, ankle_x0]`` (s, m, s, m) = time and x position of the
point's first contact sample of the current contact; ``t0 = NaN`` means "not in contact"
(:func:`new_contact_memory`). NaN never reaches a force: a point in contact always has a finite
t0 (it is set on the first contact sample before it is used), a point out of contact returns 0.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numba
import numpy as np

from exo_env.params import ConfigError, ParamGroup, as_array, config_path, param
from exo_env.plant.jit import hot_njit

# Ranges: heights are coordinates in the gait data's frame (its origin is the data's choice),
# hence the generous span; stiffness and damping upper limits lie two orders of magnitude above
# any value fitted to human walking (thesis: <= 6.5e4 N/m, <= 1e3 N·s/m).
_Y_RANGE = dict(low=-2.0, high=2.0)
_K_RANGE = dict(low=0.0, high=1.0e7)
_C_RANGE = dict(low=0.0, high=1.0e5)


@dataclasses.dataclass(frozen=True)
class ContactParams(ParamGroup):
    """Constants of the toe/ankle spring–damper GRF model.

    Defaults: thesis Table 3.5 (fitted by hand to HuMoD). The thresholds and the blend offset
    are coordinates of HuMoD's frame (ground at y = 0) and the stiffnesses were tuned to HuMoD's
    marker kinematics, so for any other gait data identify the constants from that data's GRF
    (:func:`exo_env.plant.contact_fit.fit_contact_model`).
    """

    toe_threshold_y_m: float = param(
        0.03, unit="m", doc="y_G1,thres: toe joint height below which the toe touches", **_Y_RANGE
    )
    ankle_threshold_y_m: float = param(
        0.099, unit="m", doc="y_G2,thres: ankle joint height below which the heel touches", **_Y_RANGE
    )
    toe_stiffness_x_n_m: float = param(694.9, unit="N/m", doc="k_x,G1: toe horizontal stiffness", **_K_RANGE)
    toe_stiffness_y_n_m: float = param(13782.0, unit="N/m", doc="k_y,G1: toe vertical stiffness", **_K_RANGE)
    ankle_stiffness_x_n_m: float = param(8634.0, unit="N/m", doc="k_x,G2: ankle horizontal stiffness", **_K_RANGE)
    ankle_stiffness_y_n_m: float = param(64851.0, unit="N/m", doc="k_y,G2: ankle vertical stiffness", **_K_RANGE)
    toe_damping_x_ns_m: float = param(
        1.021e-4, unit="N·s/m", doc="c_x,G1: toe horizontal damping (on the treadmill-frame velocity)", **_C_RANGE
    )
    toe_damping_y_ns_m: float = param(
        997.1, unit="N·s/m", doc="c_y,G1: toe vertical damping (moving down only)", **_C_RANGE
    )
    ankle_damping_x_ns_m: float = param(
        53.30, unit="N·s/m", doc="c_x,G2: ankle horizontal damping (on the treadmill-frame velocity)", **_C_RANGE
    )
    ankle_damping_y_ns_m: float = param(
        1.044e-4, unit="N·s/m", doc="c_y,G2: ankle vertical damping (moving down only)", **_C_RANGE
    )
    blend_gain_1_m: float = param(
        10.0, unit="1/m", doc="a1: steepness of the ankle->toe blend α", low=0.0, low_open=True, high=1000.0
    )
    blend_offset_m: float = param(
        0.1, unit="m", doc="a2: ankle-ahead-of-hip distance x_G2 - x_H at which α = 0.5", low=-1.0, high=1.0
    )
    ground_y_m: float = param(0.0, unit="m", doc="y_C: ground height (y of the centre of pressure)", **_Y_RANGE)
    heel_cop_offset_m: float = param(
        0.0,
        unit="m",
        doc="u_H: the ankle point's force acts this far behind the ankle joint along the foot line G1-G2 "
        "(the heel's centre of pressure; 0 = at the joint, the thesis)",
        low=-0.1,
        high=0.15,
    )
    toe_cop_offset_m: float = param(
        0.0,
        unit="m",
        doc="u_T: the toe point's force acts this far ahead of the toe joint along the foot line G2-G1 "
        "(the forefoot's centre of pressure; 0 = at the joint, the thesis)",
        low=-0.1,
        high=0.15,
    )
    toe_contact_after_heel: bool = param(
        False,
        unit="-",
        doc="true: a toe contact can begin only while the ankle point is in contact (heel-to-toe roll-over, "
        "docs/MODEL.md §5.1); false: the thesis's independent thresholds",
    )

    def __post_init__(self) -> None:
        # every constant is a real number (a YAML string such as "nan" or "low" is an error), the
        # structure switch true or false
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.metadata.get("kind") == "bool":
                if not isinstance(value, bool):
                    raise ConfigError(f"{type(self).__name__}: '{f.name}' must be true or false, got {value!r}")
                continue
            if isinstance(value, (bool, str, tuple)) or not isinstance(value, (int, float)):
                raise ConfigError(f"{type(self).__name__}: '{f.name}' must be a number, got {value!r}")
        super().__post_init__()
        for f in dataclasses.fields(self):
            if f.metadata.get("kind") != "bool":
                object.__setattr__(self, f.name, float(getattr(self, f.name)))

    @classmethod
    def from_mapping(cls, data, source: str = "") -> ContactParams:
        """As :meth:`ParamGroup.from_mapping`; errors raised by the checks above name ``source`` too."""
        try:
            return super().from_mapping(data, source)
        except ConfigError as exc:
            if source and source not in str(exc):
                raise ConfigError(f"{source}: {exc}") from None
            raise

    @classmethod
    def load(cls, name_or_path: str | Path = "thesis_humod") -> ContactParams:
        """Load ``configs/contact/NAME.yaml`` or a path to such a file."""
        return cls.from_yaml(config_path("contact", name_or_path, "contact"))

    def to_array(self) -> np.ndarray:
        """Packed constants for the compiled kernel (layout: :data:`CONTACT_ARRAY_FIELDS`)."""
        return as_array(self, CONTACT_ARRAY_FIELDS)


CONTACT_ARRAY_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(ContactParams))
# Indices into the packed array (same order as the fields).
(
    C_TOE_THRES,
    C_ANKLE_THRES,
    C_TOE_KX,
    C_TOE_KY,
    C_ANKLE_KX,
    C_ANKLE_KY,
    C_TOE_CX,
    C_TOE_CY,
    C_ANKLE_CX,
    C_ANKLE_CY,
    C_A1,
    C_A2,
    C_GROUND_Y,
    C_HEEL_COP,
    C_TOE_COP,
    C_TOE_AFTER_HEEL,
) = range(16)
CONTACT_SIZE = 16
assert len(CONTACT_ARRAY_FIELDS) == CONTACT_SIZE
# The constants in which the force is linear (for a fixed contact history), in array order.
LINEAR_FIELDS: tuple[str, ...] = CONTACT_ARRAY_FIELDS[C_TOE_KX : C_ANKLE_CY + 1]

# Longest time a touchdown is traced back from the first sample in contact [s].
TOUCHDOWN_LOOKBACK_S = 0.005

# Layout of the contact memory.
M_TOE_T0, M_TOE_X0, M_ANKLE_T0, M_ANKLE_X0 = 0, 1, 2, 3
MEMORY_SIZE = 4


def new_contact_memory() -> np.ndarray:
    """A contact memory with both points out of contact."""
    return np.full(MEMORY_SIZE, np.nan)


# ---------------------------------------------------------------------------------------------
# Compiled kernel
# ---------------------------------------------------------------------------------------------
@hot_njit
def _point_force(
    t: float,
    x: float,
    y: float,
    vx: float,
    vy: float,
    belt_speed: float,
    threshold: float,
    kx: float,
    ky: float,
    cx: float,
    cy: float,
    memory: np.ndarray,
    i_t0: int,
) -> tuple[float, float]:
    """(F_x,i, F_y,i) [N] of one contact point; updates its memory slots i_t0, i_t0 + 1."""
    if not y < threshold:  # out of contact (Eq. 3.68-3.69): forget the anchor
        memory[i_t0] = np.nan
        memory[i_t0 + 1] = np.nan
        return 0.0, 0.0
    if math.isnan(memory[i_t0]):
        # first contact sample: anchor the belt point where the joint crossed the threshold,
        # found by stepping back along its velocity (so the anchor does not depend on when the
        # crossing happens to be sampled; at most one touchdown window, TOUCHDOWN_LOOKBACK_S)
        back = (threshold - y) / -vy if vy < 0.0 else 0.0
        back = min(back, TOUCHDOWN_LOOKBACK_S)
        memory[i_t0] = t - back
        memory[i_t0 + 1] = x - vx * back
    anchor_x = memory[i_t0 + 1] - (t - memory[i_t0]) * belt_speed  # x_C,i: rides on the belt
    fx = kx * (anchor_x - x) - cx * vx
    fy = ky * (threshold - y) - cy * min(0.0, vy)
    return fx, fy


@hot_njit
def contact_force(
    t: float,
    toe_x: float,
    toe_y: float,
    toe_vx: float,
    toe_vy: float,
    ankle_x: float,
    ankle_y: float,
    ankle_vx: float,
    ankle_vy: float,
    hip_x: float,
    belt_speed: float,
    memory: np.ndarray,
    C: np.ndarray,
) -> tuple[float, float, float, float]:
    """Ground force on the foot and its point of application.

    Inputs: time t [s]; toe joint G1 and ankle joint G2 positions [m] and velocities [m/s]
    (treadmill frame); hip x [m]; belt speed [m/s] (>= 0, belt moving in -x); the contact
    ``memory`` (length 4, updated in place); ``C`` = :meth:`ContactParams.to_array`.
    Returns ``(F_x, F_y, x_C, y_C)``: force of the ground on the foot [N] and the contact point
    (centre of pressure) [m].
    """
    if C[C_TOE_AFTER_HEEL] != 0.0 and math.isnan(memory[M_TOE_T0]) and not ankle_y < C[C_ANKLE_THRES]:
        # heel-to-toe roll-over (docs/MODEL.md §5.1): no toe touch-down while the heel is in the air
        ftx, fty = 0.0, 0.0
    else:
        ftx, fty = _point_force(
            t,
            toe_x,
            toe_y,
            toe_vx,
            toe_vy,
            belt_speed,
            C[C_TOE_THRES],
            C[C_TOE_KX],
            C[C_TOE_KY],
            C[C_TOE_CX],
            C[C_TOE_CY],
            memory,
            M_TOE_T0,
        )
    fax, fay = _point_force(
        t,
        ankle_x,
        ankle_y,
        ankle_vx,
        ankle_vy,
        belt_speed,
        C[C_ANKLE_THRES],
        C[C_ANKLE_KX],
        C[C_ANKLE_KY],
        C[C_ANKLE_CX],
        C[C_ANKLE_CY],
        memory,
        M_ANKLE_T0,
    )
    # alpha: 0 = ankle carries the load, 1 = toe (Eq. 3.71 mirrored into the project frame)
    alpha = 0.5 + 0.5 * math.tanh(C[C_A1] * (hip_x - ankle_x + C[C_A2]))
    fx = (1.0 - alpha) * fax + alpha * ftx
    fy = max(0.0, (1.0 - alpha) * fay + alpha * fty)  # the ground cannot pull
    if C[C_HEEL_COP] != 0.0 or C[C_TOE_COP] != 0.0:
        # centres of pressure on the foot line (docs/MODEL.md §5.1): behind the ankle, ahead of the toe joint
        dx, dy = toe_x - ankle_x, toe_y - ankle_y
        ex = dx / math.sqrt(dx * dx + dy * dy)  # x of the unit vector G2 -> G1 (|G1 - G2| = l1 > 0)
        xc = (1.0 - alpha) * (ankle_x - C[C_HEEL_COP] * ex) + alpha * (toe_x + C[C_TOE_COP] * ex)
    else:
        xc = (1.0 - alpha) * ankle_x + alpha * toe_x
    return fx, fy, xc, C[C_GROUND_Y]


@hot_njit
def knee_moment(fx: float, fy: float, xc: float, yc: float, xk: float, yk: float) -> float:
    """M_GRF [N·m]: moment about the knee K of the force (fx, fy) applied at (xc, yc)."""
    return (xc - xk) * fy - (yc - yk) * fx


@hot_njit
def contact_force_along(
    k: int,
    t: np.ndarray,
    toe: np.ndarray,
    toe_v: np.ndarray,
    ankle: np.ndarray,
    ankle_v: np.ndarray,
    hip_x: np.ndarray,
    belt_speed: float,
    memory: np.ndarray,
    C: np.ndarray,
) -> tuple[float, float, float, float]:
    """:func:`contact_force` at sample ``k`` of a motion given as arrays: times ``t`` (n,) [s],
    toe and ankle points and their velocities (n, 2) [m, m/s], hip x (n,) [m]."""
    return contact_force(
        t[k],
        toe[k, 0],
        toe[k, 1],
        toe_v[k, 0],
        toe_v[k, 1],
        ankle[k, 0],
        ankle[k, 1],
        ankle_v[k, 0],
        ankle_v[k, 1],
        hip_x[k],
        belt_speed,
        memory,
        C,
    )


@numba.njit(cache=True, error_model="numpy")
def _evaluate(t, toe, toe_v, ankle, ankle_v, hip_x, knee, belt_speed, memory, C, out):
    for k in range(t.shape[0]):
        fx, fy, xc, yc = contact_force_along(k, t, toe, toe_v, ankle, ankle_v, hip_x, belt_speed, memory, C)
        out[k, 0] = fx
        out[k, 1] = fy
        out[k, 2] = xc
        out[k, 3] = yc
        out[k, 4] = knee_moment(fx, fy, xc, yc, knee[k, 0], knee[k, 1])


@numba.njit(cache=True, error_model="numpy")
def _moment_series(force, point, knee, out):
    for k in range(force.shape[0]):
        out[k] = knee_moment(force[k, 0], force[k, 1], point[k, 0], point[k, 1], knee[k, 0], knee[k, 1])


def _as_points(name: str, values: np.ndarray, n: int) -> np.ndarray:
    a = np.ascontiguousarray(values, dtype=np.float64)
    if a.shape != (n, 2):
        raise ValueError(f"contact trajectory: '{name}' must have shape ({n}, 2), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"contact trajectory: '{name}' contains non-finite values")
    return a


@dataclasses.dataclass(frozen=True)
class ContactEvaluation:
    """The model along a trajectory: force [N], contact point [m], knee moment [N·m] (n samples),
    and the contact memory after the last sample."""

    force: np.ndarray  # (n, 2): F_x, F_y of the ground on the foot
    contact_point: np.ndarray  # (n, 2): x_C, y_C
    knee_moment: np.ndarray  # (n,): M_GRF about the knee (zeros if no knee was given)
    memory: np.ndarray  # (4,)


def evaluate_contact(
    t: np.ndarray,
    toe: np.ndarray,
    toe_v: np.ndarray,
    ankle: np.ndarray,
    ankle_v: np.ndarray,
    hip_x: np.ndarray,
    belt_speed: float,
    params: ContactParams | np.ndarray,
    memory: np.ndarray | None = None,
    knee: np.ndarray | None = None,
) -> ContactEvaluation:
    """Evaluate the model sample by sample along a prescribed trajectory.

    ``t`` (n,) increasing times [s]; ``toe``, ``ankle`` (n, 2) positions [m]; ``toe_v``,
    ``ankle_v`` (n, 2) velocities [m/s]; ``hip_x`` (n,) [m]; ``knee`` (n, 2) [m] for the knee
    moment. The samples are processed in order (the compiled :func:`contact_force` in a loop)
    because of the contact memory; ``memory`` (default: no contact) is copied, not modified.
    """
    t = np.ascontiguousarray(t, dtype=np.float64)
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)):
        raise ValueError("contact trajectory: 't' must be a non-empty 1-D array of finite times")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("contact trajectory: 't' must be strictly increasing")
    n = t.size
    hip = np.ascontiguousarray(hip_x, dtype=np.float64)
    if hip.shape != (n,) or not np.all(np.isfinite(hip)):
        raise ValueError(f"contact trajectory: 'hip_x' must be a finite array of shape ({n},)")
    if not (math.isfinite(belt_speed) and belt_speed >= 0.0):
        raise ValueError(f"contact trajectory: 'belt_speed' must be finite and >= 0, got {belt_speed}")
    C = params.to_array() if isinstance(params, ContactParams) else np.ascontiguousarray(params, dtype=np.float64)
    if C.shape != (CONTACT_SIZE,):
        raise ValueError(f"contact constants must have shape ({CONTACT_SIZE},), got {C.shape}")
    mem = new_contact_memory() if memory is None else np.array(memory, dtype=np.float64)
    if mem.shape != (MEMORY_SIZE,):
        raise ValueError(f"contact memory must have shape ({MEMORY_SIZE},), got {mem.shape}")
    knee_arr = np.zeros((n, 2)) if knee is None else _as_points("knee", knee, n)
    out = np.empty((n, 5))
    _evaluate(
        t,
        _as_points("toe", toe, n),
        _as_points("toe_v", toe_v, n),
        _as_points("ankle", ankle, n),
        _as_points("ankle_v", ankle_v, n),
        hip,
        knee_arr,
        float(belt_speed),
        mem,
        C,
        out,
    )
    moment = out[:, 4] if knee is not None else np.zeros(n)
    return ContactEvaluation(out[:, :2].copy(), out[:, 2:4].copy(), moment.copy(), mem)


def knee_moment_series(force: np.ndarray, contact_point: np.ndarray, knee: np.ndarray) -> np.ndarray:
    """:func:`knee_moment` along (n, 2) arrays of force [N], contact point and knee [m] -> (n,)."""
    force = np.ascontiguousarray(force, dtype=np.float64)
    n = force.shape[0]
    out = np.empty(n)
    _moment_series(
        _as_points("force", force, n), _as_points("contact_point", contact_point, n), _as_points("knee", knee, n), out
    )
    return out


def gait_contact_config(cycle) -> str | Path:
    """The contact model of a gait cycle when none is given: the sidecar key ``contact_params``
    (a name in ``configs/contact/`` or a YAML path, relative to the sidecar's folder), else the
    shipped fit ``configs/contact/NAME.yaml``. ``ValueError`` naming both places when neither exists."""
    from exo_env.gait.sidecar import sidecar_config  # the gait package imports the plant
    from exo_env.paths import CONFIG_DIR

    named = sidecar_config(cycle, "contact_params", "contact")
    if named is not None:
        return named
    path = CONFIG_DIR / "contact" / f"{cycle.name}.yaml"
    if not path.exists():
        raise ValueError(
            f"grf='model' needs a contact model fitted to gait '{cycle.name}' (a sidecar key 'contact_params', or "
            f"{path.name} in configs/contact/): run `exo fit-grf --gait ... --out DIR/contact.yaml` and add "
            '"contact_params": "contact.yaml" to the sidecar, pass contact=NAME_OR_PATH, or use grf=\'data\''
        )
    return path
