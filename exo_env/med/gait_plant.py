"""The gait-driven swing leg (``plant="gait"``): parameters, the recorded reference, calibration.

Segments: thigh from the OpenSim model (``femur_r`` of ``subject01.osim``: mass, mass centre,
sagittal inertia; length = the recorded hip-knee distance, prescribed in time), shank and foot from the
gait's leg parameters (``configs/leg/``). The recorded gait gives, as periodic cubic splines over
the cycle: the hip path, the thigh and shank angles (the reference), the foot angle relative to
the shank, and the stance (left) ankle x (the right ankle half a cycle later, docs/MODEL-MED.md §4).
The hip and knee torques that make the leg follow the recording exactly are its inverse dynamics
along the splines, so that u = 0 replays the recording (up to the integrator's error).

Heel strike: the heel point (the model's ``R.Heel`` marker, fixed in the foot) descending
through its recorded heel-strike height after half the nominal swing. The ankle, which the
specification names, dips 5 mm below its heel-strike height from 68 % to 93 % of the recorded
swing, so an ankle event would end the replay at 0.30 s instead of 0.44 s (docs/MODEL-MED.md).

``python -m exo_env.med.gait_plant GAIT`` recomputes the calibration scale κ and rewrites
``configs/med/gait/<gait>.yaml`` (for a gait without one, first written from the template
gait's: its thigh model and nominal gains).
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from exo_env.gait import GaitCycle, load_gait
from exo_env.gait.opensim import read_osim
from exo_env.med import cgb as K
from exo_env.med import gait_kernel as GK
from exo_env.med.gait_leg_eqs import dynamics
from exo_env.med.state_map import RecordedSwing, recorded_swing
from exo_env.params import CONFIG_DIR, ConfigError, load_yaml_mapping
from exo_env.paths import DATA_DIR
from exo_env.plant.leg import leg_params_of_gait

GAIT_CONFIG_DIR = CONFIG_DIR / "med" / "gait"
#: heel point (the OpenSim ``R.Heel`` marker) in the foot frame: along toe->ankle, and normal (+90°), m
HEEL_OFFSET_M = (0.0596022, 0.0539547)
#: the NMS model's ratio z_hs(5 N·m) / z_hs(0) = 0.7903 / 0.5882 (Kreuk 2021, closed-loop results)
TARGET_RATIO = 0.7903 / 0.5882
MED_SEGMENTS = ("shank", "thigh")
CALIBRATION_TORQUE_NM = 5.0


@dataclasses.dataclass(frozen=True)
class GaitPlantConfig:
    """Impedance around the recording (nominal gains, N·m/rad and N·m·s/rad) and its scale κ."""

    kappa: float
    hip_stiffness: float
    hip_damping: float
    knee_stiffness: float
    knee_damping: float
    osim: str

    @classmethod
    def load(cls, gait_name: str) -> GaitPlantConfig:
        path = GAIT_CONFIG_DIR / f"{gait_name}.yaml"
        if not path.is_file():
            raise ConfigError(
                f"{path.name}: no gait-plant configuration for gait {gait_name!r} "
                f"(configs/med/gait/; compute one with python -m exo_env.med.gait_plant {gait_name})"
            )
        d = load_yaml_mapping(path)
        keys = (
            "kappa",
            "hip_stiffness_nm_rad",
            "hip_damping_nms_rad",
            "knee_stiffness_nm_rad",
            "knee_damping_nms_rad",
            "osim",
        )
        missing = [k for k in keys if k not in d]
        if missing:
            raise ConfigError(f"{path.name}: missing key(s) {missing}")
        vals = []
        for k in keys[:5]:
            v = d[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (0.0 <= float(v) <= 1e4):
                raise ConfigError(f"{path.name}: {k} must be a number in [0, 1e4], got {v!r}")
            vals.append(float(v))
        return cls(*vals, osim=str(d["osim"]))


def thigh_params(osim: str | Path) -> tuple[float, float, float, float]:
    """(mass kg, inertia about the CM kg m², CM distance from the hip along hip->knee m, CM
    normal offset m) of ``femur_r``. The femur frame's -y axis is taken as the hip->knee line."""
    path = Path(osim)
    if not path.is_absolute():
        path = DATA_DIR / path
    model = read_osim(path)
    b = model.bodies["femur_r"]
    return float(b.mass), float(b.inertia[2]), float(-b.mass_center[1]), float(b.mass_center[0])


@dataclasses.dataclass(frozen=True)
class GaitPlant:
    """Everything the compiled gait-plant step needs, built once per gait."""

    P: np.ndarray  # segment parameters (gait_leg_eqs.P_NAMES)
    T: np.ndarray  # prescribed-input table (gait_kernel.T_*), from toe-off
    tab_dt: float  # s
    swing: RecordedSwing
    heel_y_hs: float  # m
    config: GaitPlantConfig
    splines: dict  # name -> CubicSpline over the cycle (time from the cycle's heel strike)
    t_toe_off: float  # s, in the cycle's time
    toe_ground_y: float = 0.0  # m, the recorded toe (MTP) joint's height in foot-flat stance

    def g_array(self, med_segment: str, phase_offset_s: float) -> np.ndarray:
        c = self.config
        G = np.zeros(GK.G_SIZE)
        G[GK.G_KH], G[GK.G_DH] = c.kappa * c.hip_stiffness, c.kappa * c.hip_damping
        G[GK.G_KK], G[GK.G_DK] = c.kappa * c.knee_stiffness, c.kappa * c.knee_damping
        G[GK.G_ON_SHANK] = 1.0 if med_segment == "shank" else 0.0
        G[GK.G_C_HIP], G[GK.G_L] = self.swing.c_hip_m, self.swing.leg_length_m
        G[GK.G_HEEL_E], G[GK.G_HEEL_N] = HEEL_OFFSET_M
        G[GK.G_HEEL_Y_HS] = self.heel_y_hs
        G[GK.G_ARM_T] = 0.5 * self.swing.duration_s
        G[GK.G_TAB_DT] = self.tab_dt
        G[GK.G_T0] = phase_offset_s
        return G

    def reference_state(self, t_rel: float) -> np.ndarray:
        """Recorded leg state [φ3, φ2, φ̇3, φ̇2] at t_rel s after toe-off."""
        tc = self.t_toe_off + t_rel
        s = self.splines
        return np.array([s["p3"](tc), s["p2"](tc), s["p3"](tc, 1), s["p2"](tc, 1)])

    def with_config(self, config: GaitPlantConfig) -> GaitPlant:
        return dataclasses.replace(self, config=config)


def _periodic(t: np.ndarray, v: np.ndarray, period: float) -> CubicSpline:
    return CubicSpline(np.r_[t, period], np.r_[v, v[0]], bc_type="periodic")


def build_gait_plant(
    cycle: GaitCycle,
    config: GaitPlantConfig | None = None,
    leg_length_m: float = 1.0,
    h: float = 1e-3,
    horizon_s: float = 3.0,
) -> GaitPlant:
    """Splines of the recording, segment parameters and the table sampled every h/2 from toe-off
    over ``horizon_s`` (the cycle repeats periodically)."""
    config = config or GaitPlantConfig.load(cycle.name)
    swing = recorded_swing(cycle, leg_length_m)
    leg = leg_params_of_gait(cycle)
    m3, J3, c3, n3 = thigh_params(config.osim)
    per = cycle.period_s
    t = cycle.t - cycle.t[0]
    ang = cycle.segment_angles()
    hk = np.linalg.norm(cycle.hip - cycle.knee, axis=1)
    to = swing.toe_off_index
    # thigh length: prescribed, the recorded hip-knee distance (OpenSim's knee centre translates
    # with the knee angle, 0.454-0.468 m over the swing); P holds its heel-strike value
    l3 = float(hk[0])
    # thigh frame of the derivation: at the knee, ζ toward the hip, η = ζ rotated +90°
    P = np.array(
        [
            m3,
            J3,
            l3,
            l3 - c3,
            -n3,
            leg.shank_mass_kg,
            leg.shank_inertia_kg_m2,
            leg.shank_length_m,
            leg.shank_cm_along_m,
            leg.shank_cm_normal_m,
            leg.foot_mass_kg,
            leg.foot_inertia_kg_m2,
            leg.foot_length_m,
            leg.foot_cm_along_m,
            leg.foot_cm_normal_m,
            leg.gravity_m_s2,
        ]
    )
    ankle_left_x = cycle.ankle[:, 0]
    spl = {
        "xH": _periodic(t, cycle.hip[:, 0], per),
        "yH": _periodic(t, cycle.hip[:, 1], per),
        "p3": _periodic(t, ang["phi3"], per),
        "p2": _periodic(t, ang["phi2"], per),
        "beta": _periodic(t, ang["phi1"] - ang["phi2"], per),
        "xA": _periodic(t, ankle_left_x, per),
        "l3": _periodic(t, hk, per),
    }
    t_to = float(t[to])
    tab_dt = 0.5 * h
    tr = np.arange(round(horizon_s / tab_dt) + 2) * tab_dt
    tc = t_to + tr
    T = np.zeros((tr.size, GK.T_COLS))
    T[:, GK.T_AXH], T[:, GK.T_AYH] = spl["xH"](tc, 2), spl["yH"](tc, 2)
    T[:, GK.T_BETA], T[:, GK.T_BETA_D], T[:, GK.T_BETA_DD] = spl["beta"](tc), spl["beta"](tc, 1), spl["beta"](tc, 2)
    T[:, GK.T_P3], T[:, GK.T_P2] = spl["p3"](tc), spl["p2"](tc)
    T[:, GK.T_P3_D], T[:, GK.T_P2_D] = spl["p3"](tc, 1), spl["p2"](tc, 1)
    T[:, GK.T_XH], T[:, GK.T_XH_D], T[:, GK.T_YH] = spl["xH"](tc), spl["xH"](tc, 1), spl["yH"](tc)
    # stance (left) ankle: the right ankle half a cycle later
    T[:, GK.T_XL], T[:, GK.T_XL_D] = spl["xA"](tc + 0.5 * per), spl["xA"](tc + 0.5 * per, 1)
    T[:, GK.T_L3], T[:, GK.T_L3_D], T[:, GK.T_L3_DD] = spl["l3"](tc), spl["l3"](tc, 1), spl["l3"](tc, 2)
    tau_h, tau_k = inverse_dynamics(P, spl, tc)
    T[:, GK.T_TAU_H], T[:, GK.T_TAU_K] = tau_h, tau_k
    plant = GaitPlant(
        P=P,
        T=T,
        tab_dt=tab_dt,
        swing=swing,
        heel_y_hs=0.0,
        config=config,
        splines=spl,
        t_toe_off=t_to,
        toe_ground_y=toe_ground_height(cycle),
    )
    # threshold: the plant's heel on the reference at the recorded heel strike
    y_hs = plant.reference_state(swing.duration_s)
    G = plant.g_array("shank", 0.0)
    heel_y_hs = float(GK.heel_y(y_hs[0], y_hs[1], swing.duration_s, P, G, T))
    return dataclasses.replace(plant, heel_y_hs=heel_y_hs)


def toe_ground_height(cycle: GaitCycle) -> float:
    """The recorded right toe (MTP) joint's height in foot-flat stance (m): its median over the
    samples that carry more than half the body weight; toe clearance is measured above it."""
    flat = cycle.grf[:, 1] > 0.5 * cycle.subject_mass_kg * 9.81
    return float(np.median(cycle.toe[flat, 1])) if flat.any() else float(np.min(cycle.toe[:, 1]))


def toe_clearance(plant: GaitPlant, y: np.ndarray, t_rel: float, G: np.ndarray) -> float:
    """The toe's height above its stance height (m) in the leg state ``y`` [φ3, φ2, …] at
    ``t_rel`` s after toe-off."""
    return float(GK.toe_y(y[0], y[1], t_rel, plant.P, G, plant.T)) - plant.toe_ground_y


def mid_swing_minimum(clearance: np.ndarray) -> float | None:
    """The minimum toe clearance of a swing (m): the lowest value between the first and the last
    local maximum of the toe's clearance over the swing (the toe rises after toe-off, dips at
    mid-swing, rises again before heel strike); None without two maxima (no mid-swing dip)."""
    c = np.asarray(clearance, dtype=float)
    c = c[np.isfinite(c)]
    peaks = [i for i in range(1, len(c) - 1) if c[i] > c[i - 1] and c[i] >= c[i + 1]]
    if len(peaks) < 2:
        return None
    return float(np.min(c[peaks[0] : peaks[-1] + 1]))


def recorded_min_toe_clearance(plant: GaitPlant, cycle: GaitCycle, dt: float = 1e-3) -> float | None:
    """:func:`mid_swing_minimum` of the recorded toe over the recorded swing (toe-off to heel
    strike), the cycle's samples interpolated every ``dt`` s."""
    t = cycle.t - cycle.t[0]
    ts = plant.t_toe_off + np.arange(0.0, plant.swing.duration_s + 0.5 * dt, dt)
    toe = np.interp(ts % cycle.period_s, t, cycle.toe[:, 1], period=cycle.period_s)
    return mid_swing_minimum(toe - plant.toe_ground_y)


def inverse_dynamics(P: np.ndarray, spl: dict, tc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hip and knee torques (N·m) that make the leg follow the splines at the cycle times tc:
    Q = M q̈ - f, with Q = [τ_h - M_k, M_k]."""
    tau_h = np.empty(tc.size)
    tau_k = np.empty(tc.size)
    cols = [
        spl["p3"](tc),
        spl["p2"](tc),
        spl["p3"](tc, 1),
        spl["p2"](tc, 1),
        spl["xH"](tc, 2),
        spl["yH"](tc, 2),
        spl["beta"](tc),
        spl["beta"](tc, 1),
        spl["beta"](tc, 2),
        spl["l3"](tc),
        spl["l3"](tc, 1),
        spl["l3"](tc, 2),
    ]
    a3, a2 = spl["p3"](tc, 2), spl["p2"](tc, 2)
    for i in range(tc.size):
        m11, m12, m22, f1, f2 = dynamics(*(float(c[i]) for c in cols), P)
        q1 = m11 * a3[i] + m12 * a2[i] - f1
        q2 = m12 * a3[i] + m22 * a2[i] - f2
        tau_k[i] = q2
        tau_h[i] = q1 + q2
    return tau_h, tau_k


@lru_cache(maxsize=8)
def _plant_of(gait: str) -> GaitPlant:
    return build_gait_plant(load_gait(gait))


def gait_plant(gait: str | GaitCycle) -> GaitPlant:
    """The gait plant of a shipped gait (cached) or of a cycle."""
    return _plant_of(gait) if isinstance(gait, str) else build_gait_plant(gait)


def simulate(
    plant: GaitPlant,
    torque_nm: float = 0.0,
    med_segment: str = "shank",
    t_max: float = 1.0,
    h: float = 1e-3,
    dt: float = 0.01,
) -> dict:
    """Swing from the recorded toe-off with a constant MED torque; heel-strike results and the
    CGB-angle trajectory at the control instants."""
    y = plant.reference_state(0.0)
    G = plant.g_array(med_segment, 0.0)
    A = K.new_inputs()
    A[K.A_COMMAND] = torque_nm
    out = np.zeros(K.O_SIZE)
    x = np.zeros(4)
    ts, ys = [0.0], [y.copy()]
    status = K.RUNNING
    while A[K.A_TIME] < t_max - 1e-12:
        status = GK.advance(y, plant.P, G, plant.T, A, dt, h, out)
        ts.append(float(A[K.A_TIME]))
        ys.append(y.copy())
        if status != K.RUNNING:
            break
    res = {"t": np.array(ts), "y": np.array(ys), "status": status}
    if status == K.HEEL_STRIKE and GK.cgb_state(y, A[K.A_TIME], plant.P, G, plant.T, x):
        res["t_hs"] = float(A[K.A_TIME])
        res["z_hs"] = float(plant.swing.leg_length_m * (math.sin(x[0]) - math.sin(x[1])))
    return res


def landing_ratio(
    plant: GaitPlant, kappa: float, torque_nm: float = CALIBRATION_TORQUE_NM, med_segment: str = "shank"
) -> float:
    """z_hs(torque for the full swing) / z_hs(0) with impedance scale κ."""
    p = plant.with_config(dataclasses.replace(plant.config, kappa=kappa))
    z0, z1 = simulate(p, 0.0, med_segment), simulate(p, torque_nm, med_segment)
    if "z_hs" not in z0 or "z_hs" not in z1:
        raise RuntimeError(f"no heel strike with kappa = {kappa}")
    return z1["z_hs"] / z0["z_hs"]


def calibrate_kappa(
    plant: GaitPlant,
    target: float = TARGET_RATIO,
    bracket: tuple[float, float] = (50.0, 2000.0),
    med_segment: str = "shank",
) -> float:
    """κ with z_hs(5 N·m over the full swing) / z_hs(0) = target (Brent's method on the
    bracket). Raises ValueError with the largest attainable ratio when no κ reaches the target
    (the case of ``opensim_subject01``: a prescribed hip bounds the step length, docs/MODEL-MED.md)."""
    hi = bracket[1]
    k_edge = landing_edge_kappa(plant, bracket, med_segment)
    best = landing_ratio(plant, k_edge, med_segment=med_segment)
    if best < target:
        raise ValueError(
            f"{plant.swing.gait}: no impedance scale reaches the ratio {target:.4f}; the largest is "
            f"{best:.4f} at kappa = {k_edge:.4g} (landing-window edge)"
        )
    return float(brentq(lambda k: landing_ratio(plant, k, med_segment=med_segment) - target, k_edge, hi, xtol=1e-6))


def lands_in_window(
    plant: GaitPlant,
    kappa: float,
    med_segment: str = "shank",
    torque_nm: float = CALIBRATION_TORQUE_NM,
    window: float = 1.25,
) -> bool:
    """Whether the full-swing torque still lands within ``window`` × the recorded swing duration."""
    p = plant.with_config(dataclasses.replace(plant.config, kappa=kappa))
    r = simulate(p, torque_nm, med_segment)
    return "t_hs" in r and r["t_hs"] <= window * plant.swing.duration_s


def landing_edge_kappa(
    plant: GaitPlant, bracket: tuple[float, float] = (50.0, 2000.0), med_segment: str = "shank", rtol: float = 1e-4
) -> float:
    """Smallest κ (bisection) for which 5 N·m over the full swing still lands in the first landing
    window; below it the heel passes over its heel-strike height, lands late and short."""
    lo, hi = bracket
    if not lands_in_window(plant, hi, med_segment):
        raise ValueError(f"kappa = {hi} does not land in the window; widen the bracket")
    if lands_in_window(plant, lo, med_segment):
        return lo
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if lands_in_window(plant, mid, med_segment) else (mid, hi)
    return hi


#: shipped κ = this factor × the landing-edge κ (the specification's ratio is not attainable)
EDGE_MARGIN = 1.25


def fallback_kappa(plant: GaitPlant, med_segment: str = "shank") -> tuple[float, float]:
    """(κ, κ_edge): the decision for gaits whose target ratio is unattainable: κ = 1.25 κ_edge,
    close to the largest MED authority and clear of the landing-window edge."""
    edge = landing_edge_kappa(plant, med_segment=med_segment)
    return EDGE_MARGIN * edge, edge


TEMPLATE_GAIT = "opensim_subject01"


def template_lines(name: str) -> list[str]:
    """A new gait's configuration before calibration: the template gait's thigh model and nominal
    gains (its thigh stands in: the other walkers have no OpenSim model of their own), its
    comments naming ``name``."""
    lines = (GAIT_CONFIG_DIR / f"{TEMPLATE_GAIT}.yaml").read_text().splitlines()
    keep = [ln.replace(TEMPLATE_GAIT, name) for ln in lines if not ln.startswith(("kappa:", "calibration_ratio:"))]
    keep = [ln for ln in keep if not ln.startswith("# calibration:")]
    keep.insert(1, f"# The thigh's mass and inertia are {TEMPLATE_GAIT}'s (osim below): a stand-in for this walker's.")
    return keep


def main(argv: list[str] | None = None) -> None:
    import sys

    args = sys.argv[1:] if argv is None else argv
    name = args[0] if args else "opensim_subject01"
    path = GAIT_CONFIG_DIR / f"{name}.yaml"
    if not path.is_file():  # a walker without one: the template's model and gains, κ calibrated below
        path.write_text("\n".join(template_lines(name)) + "\nkappa: 300\n")
    plant = gait_plant(name)
    try:
        kappa = calibrate_kappa(plant)
        note = "calibrated to the target ratio"
    except ValueError as exc:
        kappa, edge = fallback_kappa(plant)
        note = f"target unattainable ({exc}); kappa = {EDGE_MARGIN} x landing-edge kappa {edge:.6g}"
    ratio = landing_ratio(plant, kappa)
    text = path.read_text().splitlines() if path.is_file() else []
    keep = [ln for ln in text if not ln.startswith(("kappa:", "calibration_ratio:", "# calibration:"))]
    keep.append(f"# calibration: {note}")
    keep.append(f"kappa: {kappa:.6g}")
    keep.append(f"calibration_ratio: {ratio:.6f}  # z_hs(5 N·m on the shank)/z_hs(0) with this kappa")
    path.write_text("\n".join(keep) + "\n")
    print(f"{name}: kappa = {kappa:.6g}, ratio = {ratio:.5f} (target {TARGET_RATIO:.5f}; {note}); wrote {path}")


if __name__ == "__main__":
    main()
