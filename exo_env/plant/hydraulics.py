"""Digital-hydraulic actuator: four chambers switched by ON/OFF valves between pressure rails.

Model (docs/MODEL.md §2, thesis §3.1), SI units throughout (Pa, m³, m³/s, s):

* Chamber volumes, with a dead volume V0 for hoses and valve block (the thesis gives none):
  ``V_A = V0 + A_A z1``, ``V_B = V0 + A_B (z1max - z1)``, ``V_C = V0 + A_C z2``,
  ``V_D = V0 + A_D (z2max - z2)``; a chamber whose pressure pushes +z grows with z.
* Pressure dynamics (Eq. 3.1): ``dp/dt = β(p)/V (Q - dV/dt)``.
* Effective bulk modulus of oil with entrained air (Eq. 3.3, Kim & Murrenhoff). It is
  ``β = -v/(dv/dp)`` of the mixture's normalised specific volume
  ``v(p) = (1-α)(1 + s_β (p-p0)/β0)^(-1/s_β) + α (p0/p)^(1/κ)``, so the pressure equation is
  exactly ``d(-ln v(p))/dt = (Q - dV/dt)/V``. The integrator uses that form: its residual is
  monotone in p, which makes the implicit step robust for any step length.
* Orifice flow (Eq. 3.2) ``Q = y Q_nom sqrt(|Δp|/p_nom) sign(Δp)``. Its slope is infinite at
  Δp = 0; below the laminar transition pressure ``p_tr`` the square root is replaced by the odd
  cubic ``(5/4) Δp/sqrt(p_tr) - (1/4) Δp³/p_tr^(5/2)``, which matches it in value and slope at
  ``|Δp| = p_tr`` (flow is laminar, i.e. linear, near zero pressure drop).
* Valves: each chamber has one valve per rail. A command change takes effect after the dead
  time; the newly selected valve then opens linearly over the ramp time while the previously
  open one closes (complementary openings, Fig. 3.2).
* Force (Eq. 3.8): ``F_hyd = p_A A_A - p_B A_B + ½ p_C A_C - ½ p_D A_D`` (the ½ is the CD
  cylinder's half transmission ratio, Eq. 3.6).
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np

from exo_env.checks import is_integer
from exo_env.params import ConfigError, ParamGroup, config_path, param
from exo_env.plant.jit import hot_njit

BAR = 1.0e5  # Pa
ATM_BAR = 1.01325
N_CHAMBERS = 4
# Newton tolerance of the implicit pressure step [Pa] (1e-4 bar)
PRESSURE_TOL_PA = 10.0
# Most pressure rails: the actuator has n_rails**4 valve commands, and every controller that
# searches them (the FCS-MPC's brute force over a horizon of 2 evaluates (n_rails**4)**2
# sequences per decision) or tabulates them must stay tractable; 6 rails = 1296 commands
# (1.7 million two-step sequences) and 24 valves, beyond any digital-hydraulic knee actuator
# built or studied (the thesis: 2 and 3 rails).
MAX_RAILS = 6
_RAILS_REASON = f"the valve commands grow as rails**4: {MAX_RAILS} rails give {MAX_RAILS**4} valve commands"
# Sign of each chamber's pressure force on the AB piston (C and D act through the ½ ratio).
FORCE_SIGNS = np.array([1.0, -1.0, 0.5, -0.5])


@dataclasses.dataclass(frozen=True)
class HydraulicParams(ParamGroup):
    """Cylinders, valves, rails and fluid (defaults: thesis Tables 3.1–3.3)."""

    stroke_ab_m: float = param(
        0.0896, unit="m", doc="z1,max: stroke of the AB cylinder", low=0.0, low_open=True, high=0.5
    )
    stroke_cd_m: float = param(
        0.0448, unit="m", doc="z2,max: stroke of the CD cylinder", low=0.0, low_open=True, high=0.5
    )
    area_a_m2: float = param(
        5.03e-5, unit="m²", doc="A_A: bore-side area of chamber A", low=0.0, low_open=True, high=1e-2
    )
    area_b_m2: float = param(
        2.20e-5, unit="m²", doc="A_B: rod-side area of chamber B", low=0.0, low_open=True, high=1e-2
    )
    area_c_m2: float = param(
        2.20e-5, unit="m²", doc="A_C: rod-side area of chamber C", low=0.0, low_open=True, high=1e-2
    )
    area_d_m2: float = param(
        5.03e-5, unit="m²", doc="A_D: bore-side area of chamber D", low=0.0, low_open=True, high=1e-2
    )
    dead_volume_m3: float = param(
        1.0e-6, unit="m³", doc="V0: dead volume per chamber (hoses, valve block; assumed)", low=1e-8, high=1e-4
    )
    rail_pressures_bar: tuple = param(
        (ATM_BAR, 200.0),
        unit="bar",
        doc="pressure rails, lowest first (p_LP … p_HP)",
        low=0.0,
        low_open=True,
        high=1000.0,
    )
    nominal_flow_l_min: float = param(
        1.5, unit="L/min", doc="Q_nom: nominal valve flow", low=0.0, low_open=True, high=100.0
    )
    nominal_pressure_drop_bar: float = param(
        35.0, unit="bar", doc="p_nom: nominal valve pressure drop", low=0.1, high=1000.0
    )
    laminar_transition_bar: float = param(
        0.5, unit="bar", doc="p_tr: below this drop the orifice flow is laminar (linear)", low=1e-4, high=10.0
    )
    air_content: float = param(0.002, unit="-", doc="α_oil: air volume fraction at p0", low=0.0, high=0.2)
    polytropic_exponent: float = param(1.4, unit="-", doc="κ: polytropic exponent of air", low=1.0, high=1.67)
    bulk_modulus_slope: float = param(
        11.4, unit="-", doc="s_β: pressure slope of the oil bulk modulus", low=0.0, high=30.0
    )
    bulk_modulus_bar: float = param(14000.0, unit="bar", doc="β0: oil bulk modulus at p0", low=100.0, high=1e5)
    reference_pressure_bar: float = param(
        1.0, unit="bar", doc="p0: reference pressure of the β model", low=0.01, high=10.0
    )
    valve_dead_time_s: float = param(0.002, unit="s", doc="valve dead time after a command", low=0.0, high=0.05)
    valve_ramp_time_s: float = param(0.001, unit="s", doc="valve opening/closing ramp", low=1e-5, high=0.05)
    min_pressure_bar: float = param(
        0.01, unit="bar", doc="cavitation floor: pressures are kept above this", low=1e-6, high=1.0
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        rails = tuple(float(p) for p in self.rail_pressures_bar)
        if len(rails) < 2:
            raise ConfigError("HydraulicParams: 'rail_pressures_bar' needs at least 2 rails")
        if len(rails) > MAX_RAILS:
            raise ConfigError(
                f"HydraulicParams: 'rail_pressures_bar' has {len(rails)} rails, at most {MAX_RAILS} are supported "
                f"({_RAILS_REASON})"
            )
        if any(b <= a for a, b in zip(rails, rails[1:])):
            raise ConfigError("HydraulicParams: 'rail_pressures_bar' must be strictly increasing")
        if rails[0] <= self.min_pressure_bar:
            raise ConfigError("HydraulicParams: the lowest rail must lie above 'min_pressure_bar'")
        object.__setattr__(self, "rail_pressures_bar", rails)

    @classmethod
    def load(cls, name_or_path: str = "default") -> HydraulicParams:
        """Load ``configs/hydraulics/NAME.yaml`` or a path to such a file."""
        return cls.from_yaml(config_path("hydraulics", name_or_path, "hydraulics"))

    @property
    def n_rails(self) -> int:
        return len(self.rail_pressures_bar)

    @property
    def rails_pa(self) -> np.ndarray:
        return np.asarray(self.rail_pressures_bar) * BAR

    @property
    def areas_m2(self) -> np.ndarray:
        return np.array([self.area_a_m2, self.area_b_m2, self.area_c_m2, self.area_d_m2])

    def with_rails(self, n_rails: int) -> HydraulicParams:
        """The same system with ``n_rails`` rails equally spaced between p_LP and p_HP."""
        if not is_integer(n_rails) or not 2 <= n_rails <= MAX_RAILS:
            raise ConfigError(
                f"pressure_rails must be an integer in [2, {MAX_RAILS}], got {n_rails!r} ({_RAILS_REASON})"
            )
        if n_rails == self.n_rails:
            return self
        lo, hi = self.rail_pressures_bar[0], self.rail_pressures_bar[-1]
        return self.replace(rail_pressures_bar=tuple(np.linspace(lo, hi, int(n_rails)).tolist()))

    def to_array(self) -> np.ndarray:
        """Packed constants for the compiled kernel (layout: see ``HYD_*`` indices)."""
        a = np.zeros(HYD_ARRAY_SIZE)
        a[HYD_AREAS : HYD_AREAS + 4] = self.areas_m2
        a[HYD_Z1MAX] = self.stroke_ab_m
        a[HYD_Z2MAX] = self.stroke_cd_m
        a[HYD_V0] = self.dead_volume_m3
        a[HYD_GAIN] = self.nominal_flow_l_min / 60e3 / math.sqrt(self.nominal_pressure_drop_bar * BAR)
        a[HYD_PTR] = self.laminar_transition_bar * BAR
        a[HYD_ALPHA] = self.air_content
        a[HYD_KAPPA] = self.polytropic_exponent
        a[HYD_SBETA] = self.bulk_modulus_slope
        a[HYD_BETA0] = self.bulk_modulus_bar * BAR
        a[HYD_P0] = self.reference_pressure_bar * BAR
        a[HYD_TDEAD] = self.valve_dead_time_s
        a[HYD_TRAMP] = self.valve_ramp_time_s
        a[HYD_PMIN] = self.min_pressure_bar * BAR
        # the fluid table depends on a few of these constants only and costs more than the rest
        # of a plant's construction (which training repeats at every reset): computed once each
        key = tuple(a[:HYD_SIZE].tolist())
        table = _FLUID_TABLES.get(key)
        if table is None:
            _fill_fluid_table(a)
            if len(_FLUID_TABLES) > 256:
                _FLUID_TABLES.clear()
            _FLUID_TABLES[key] = a[HYD_TABLE:].copy()
        else:
            a[HYD_TABLE:] = table
        return a


_FLUID_TABLES: dict[tuple, np.ndarray] = {}  # the fluid table of each set of constants


# Layout of the packed constants array.
HYD_AREAS, HYD_Z1MAX, HYD_Z2MAX, HYD_V0, HYD_GAIN, HYD_PTR = 0, 4, 5, 6, 7, 8
HYD_ALPHA, HYD_KAPPA, HYD_SBETA, HYD_BETA0, HYD_P0 = 9, 10, 11, 12, 13
HYD_TDEAD, HYD_TRAMP, HYD_PMIN = 14, 15, 16
HYD_SIZE = 17
# then a table of the fluid model for the hot loop: [ln p_min, 1/Δu, n] and n knots each of
# ln v and d(ln v)/du over u = ln p (see fluid_state)
HYD_TABLE = HYD_SIZE
FLUID_TABLE_N = 1024
FLUID_TABLE_P_MAX = 2000.0 * BAR  # above it (never reached in practice) the formula is used
HYD_ARRAY_SIZE = HYD_TABLE + 3 + 2 * FLUID_TABLE_N


# ---------------------------------------------------------------------------------------------
# Fluid: specific volume, bulk modulus, stored energy
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True, inline="always", error_model="numpy")
def log_specific_volume(p: float, H: np.ndarray) -> tuple[float, float]:
    """(ln v(p), 1/β(p)) of the oil–air mixture; v normalised to 1 at p0 (Eq. 3.3)."""
    alpha, kappa, s, beta0, p0 = H[HYD_ALPHA], H[HYD_KAPPA], H[HYD_SBETA], H[HYD_BETA0], H[HYD_P0]
    base = 1.0 + s * (p - p0) / beta0
    # powers written as exp/log: numba's pow with a non-integer exponent costs twice as much
    oil = (1.0 - alpha) * (math.exp(-math.log(base) / s) if s > 0.0 else math.exp(-(p - p0) / beta0))
    air = alpha * math.exp((math.log(p0) - math.log(p)) / kappa)
    v = oil + air
    # -dv/dp: the oil term's derivative is oil/(β0 base); the air term's is air/(κ p).
    dv = oil / (beta0 * base) + air / (kappa * p)
    return math.log(v), dv / v


def _fill_fluid_table(a: np.ndarray) -> None:
    """Tabulate ln v and its derivative over u = ln p for ``fluid_state`` (knots uniform in u)."""
    n = FLUID_TABLE_N
    u = np.linspace(math.log(a[HYD_PMIN]), math.log(FLUID_TABLE_P_MAX), n)
    a[HYD_TABLE] = u[0]
    a[HYD_TABLE + 1] = (n - 1) / (u[-1] - u[0])
    a[HYD_TABLE + 2] = n
    for k, uk in enumerate(u):
        p = math.exp(uk)
        lv, inv_beta = log_specific_volume(p, a)
        a[HYD_TABLE + 3 + k] = lv
        a[HYD_TABLE + 3 + n + k] = -inv_beta * p  # d(ln v)/d(ln p)


@hot_njit
def fluid_state(p: float, H: np.ndarray) -> tuple[float, float]:
    """(ln v(p), 1/β(p)) from the cubic Hermite table of ``log_specific_volume`` over ln p.

    Three times cheaper than the formula (one logarithm instead of three logarithms and two
    exponentials) and exact to ~1e-12; its 1/β is the exact derivative of its ln v, so the two
    stay consistent in the implicit pressure step. Outside the table it falls back on the
    formula.
    """
    u = math.log(p)
    x = (u - H[HYD_TABLE]) * H[HYD_TABLE + 1]
    n = int(H[HYD_TABLE + 2])
    k = int(x)
    if x < 0.0 or k >= n - 1:
        return log_specific_volume(p, H)
    t = x - k
    du = 1.0 / H[HYD_TABLE + 1]
    o = HYD_TABLE + 3
    f0, f1 = H[o + k], H[o + k + 1]
    d0, d1 = H[o + n + k] * du, H[o + n + k + 1] * du
    t2 = t * t
    t3 = t2 * t
    lv = (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * f1 + (t3 - t2) * d1
    dlv_dt = (6 * t2 - 6 * t) * f0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * f1 + (3 * t2 - 2 * t) * d1
    return lv, -dlv_dt / du / p


@numba.njit(cache=True, error_model="numpy")
def bulk_modulus(p: float, H: np.ndarray) -> float:
    """Effective bulk modulus β(p) [Pa] (Eq. 3.3)."""
    return 1.0 / log_specific_volume(p, H)[1]


def bulk_modulus_np(p: np.ndarray, hp: HydraulicParams) -> np.ndarray:
    """Vectorised β(p) [Pa], written straight from Eq. 3.3 (an independent form for tests)."""
    H = hp.to_array()
    a, k, s, b0, p0 = H[HYD_ALPHA], H[HYD_KAPPA], H[HYD_SBETA], H[HYD_BETA0], H[HYD_P0]
    p = np.asarray(p, dtype=float)
    base = 1 + s * (p - p0) / b0
    num = (1 - a) * base ** (-1 / s) + a * (p0 / p) ** (1 / k)
    den = (1 - a) / b0 * base ** (-(s + 1) / s) + a / (k * p0) * (p0 / p) ** ((k + 1) / k)
    return num / den


def stored_energy_density(p: float, hp: HydraulicParams, p_ref: float | None = None) -> float:
    """Energy stored by compressing the fluid from ``p_ref`` (default p_LP) to ``p`` [J/m³]:
    ``∫ p/β(p) dp``. Used for energy bookkeeping, not in the hot loop."""
    from scipy.integrate import quad

    p_ref = hp.rails_pa[0] if p_ref is None else p_ref
    val, _ = quad(lambda x: x / float(bulk_modulus_np(x, hp)), p_ref, p, limit=200, epsabs=1e-6)
    return val


# ---------------------------------------------------------------------------------------------
# Valves and orifices
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True, inline="always", error_model="numpy")
def orifice_flow(dp: float, opening: float, H: np.ndarray) -> tuple[float, float]:
    """Flow [m³/s] through an orifice for a pressure drop ``dp`` (upstream minus downstream,
    positive into the chamber) and its derivative d(flow)/d(dp) [m³/(s·Pa)]."""
    if opening <= 0.0:
        return 0.0, 0.0
    k = opening * H[HYD_GAIN]
    ptr = H[HYD_PTR]
    a = abs(dp)
    if a >= ptr:
        r = math.sqrt(a)
        return k * r * (1.0 if dp > 0.0 else -1.0), 0.5 * k / r
    rs = math.sqrt(ptr)
    x2 = dp * dp / (ptr * ptr)
    return k * dp / rs * (1.25 - 0.25 * x2), k / rs * (1.25 - 0.75 * x2)


@numba.njit(cache=True, error_model="numpy", inline="always")
def ramp_openings(y: np.ndarray, target: int, rate: float, y_mean: np.ndarray) -> None:
    """Move one chamber's valve openings ``y`` (one per rail) toward the rail ``target`` by
    ``rate`` (= step / ramp time), in place: the selected valve opens while the others close.
    ``y_mean`` receives the mean opening of each valve over the step."""
    for j in range(y.shape[0]):
        y0 = y[j]
        y1 = min(1.0, y0 + rate) if j == target else max(0.0, y0 - rate)
        y[j] = y1
        y_mean[j] = 0.5 * (y0 + y1)


# ---------------------------------------------------------------------------------------------
# Chambers
# ---------------------------------------------------------------------------------------------
@hot_njit
def chamber_volumes(z1: float, H: np.ndarray, out: np.ndarray) -> None:
    """Volumes V_A..V_D [m³] for the AB piston position z1 (z2 = z1/2), clipped at the strokes."""
    z1c = min(max(z1, 0.0), H[HYD_Z1MAX])
    z2c = min(max(0.5 * z1, 0.0), H[HYD_Z2MAX])
    v0 = H[HYD_V0]
    out[0] = v0 + H[HYD_AREAS + 0] * z1c
    out[1] = v0 + H[HYD_AREAS + 1] * (H[HYD_Z1MAX] - z1c)
    out[2] = v0 + H[HYD_AREAS + 2] * z2c
    out[3] = v0 + H[HYD_AREAS + 3] * (H[HYD_Z2MAX] - z2c)


@hot_njit
def chamber_pressure_step(
    p: float,
    lv: float,
    inv_beta0: float,
    vol_new: float,
    dvol: float,
    y: np.ndarray,
    rails: np.ndarray,
    h: float,
    H: np.ndarray,
    flows: np.ndarray,
    work: np.ndarray,
) -> tuple[float, float, float]:
    """One implicit step of a chamber's pressure over ``h`` seconds.

    The pressure equation in its exact form ``d(-ln v)/dt = (Q - dV/dt)/V`` is discretised
    with the θ-method, ``-ln v(p') + ln v(p) = (h [(1-θ) Q(p) + θ Q(p')] - ΔV)/V'``, where the
    weight θ adapts to the chamber's time constant τ = V/(β ∂Q/∂p): θ = ½ (trapezoidal rule,
    second order) while h <= 2τ, θ = 1 - τ/h beyond, which makes the step's amplification of a
    deviation from the quasi-static pressure exactly zero (L-stable, no ringing when the chamber
    is stiff). ``lv`` = ln v(p) and ``inv_beta0`` = 1/β(p) are passed in (kept with the
    pressure by the caller), ``vol_new`` = V' and ``dvol`` = ΔV [m³], ``y`` the mean openings
    toward each rail over the step.

    The residual is strictly increasing in p', so Newton's method is safeguarded by bisection
    bounds and converges for any h; it stops when the update is below ``PRESSURE_TOL_PA``. A root below the
    cavitation floor ``p_min`` (a chamber sucked empty faster than its valve refills it) is
    clipped to the floor. ``flows`` receives each rail's effective flow into the chamber over
    the step, (1-θ) Q(p) + θ Q(p') [m³/s], the flow that the volume balance used.

    Returns ``(p', ln v(p'), 1/β(p'))``.
    """
    pmin = H[HYD_PMIN]
    n_rails = rails.shape[0]
    # explicit part and the step's stiffness h/τ at the start pressure
    q0 = 0.0
    dq0 = 0.0
    for j in range(n_rails):
        f, df = orifice_flow(rails[j] - p, y[j], H) if y[j] > 0.0 else (0.0, 0.0)
        flows[j] = f
        q0 += f
        dq0 += df
    stiffness = h * dq0 / (vol_new * inv_beta0)  # h/τ
    theta = 0.5 if stiffness <= 2.0 else 1.0 - 1.0 / stiffness
    explicit = (1.0 - theta) * h * q0

    # bracket [lo, hi] of the root, with the residuals at its ends once known
    lo, hi = pmin, 10.0 * max(p, rails[n_rails - 1]) + 1e7
    r_lo, r_hi = math.nan, math.nan
    # first Newton update from p itself, where ln v, 1/β, Q and dQ/dp are already known
    r = (dvol - h * q0) / vol_new
    if r > 0.0:
        hi, r_hi = p, r
    else:
        lo, r_lo = p, r
    x = p - r / (inv_beta0 + theta * h * dq0 / vol_new)
    if abs(x - p) < PRESSURE_TOL_PA and x > pmin:
        # converged in one update: take it (with the fluid model evaluated there, so that the
        # ln v and 1/β kept with the pressure never drift from it)
        lv_x, inv_beta = fluid_state(x, H)
        return x, lv_x, inv_beta
    if x <= pmin:
        x = pmin
    elif x >= hi:
        x = 0.5 * (lo + hi)
    at_floor_checked = x == pmin
    lv_x, inv_beta = lv, inv_beta0
    r_prev = abs(r)
    last_side = 0
    for _ in range(60):
        lv_x, inv_beta = fluid_state(x, H)
        q_x = 0.0
        dq = 0.0
        for j in range(n_rails):
            f, df = orifice_flow(rails[j] - x, y[j], H) if y[j] > 0.0 else (0.0, 0.0)
            work[j] = f
            q_x += f
            dq += df
        r = -lv_x + lv - (explicit + theta * h * q_x - dvol) / vol_new
        side = 1 if r > 0.0 else -1
        if side > 0:
            hi, r_hi = x, r
            if x == pmin:  # the root lies below the cavitation floor: stay on it
                break
        else:
            lo, r_lo = x, r
        if side == last_side:  # Illinois: the other end went stale, weaken its pull
            if side > 0:
                r_lo *= 0.5
            else:
                r_hi *= 0.5
        last_side = side
        xn = x - r / (inv_beta + theta * h * dq / vol_new)
        if abs(xn - x) < PRESSURE_TOL_PA or hi - lo < PRESSURE_TOL_PA:
            # converged: take the last update, with ln v to first order (the flows of the
            # last iterate are kept: they only feed the energy integrals)
            if xn > pmin:
                lv_x -= (xn - x) * inv_beta
                x = xn
            else:
                x = pmin
                lv_x, inv_beta = fluid_state(x, H)
            break
        if xn <= pmin and not at_floor_checked:
            xn = pmin  # try the floor once before anything else
            at_floor_checked = True
        elif not (math.isnan(r_lo) or math.isnan(r_hi)) and (xn <= lo or xn >= hi or abs(r) > 0.25 * r_prev):
            # Newton oscillates across the orifice's square-root kink or left the bracket:
            # the secant through both ends of the bracket (Illinois variant) converges instead
            xn = lo - r_lo * (hi - lo) / (r_hi - r_lo)
            if not lo < xn < hi:
                xn = 0.5 * (lo + hi)
        elif xn <= lo or xn >= hi:
            xn = 0.5 * (lo + hi)
        r_prev = abs(r)
        x = xn
    for j in range(n_rails):
        flows[j] = (1.0 - theta) * flows[j] + theta * work[j]
    return x, lv_x, inv_beta


@hot_njit
def hydraulic_force(p: np.ndarray, H: np.ndarray) -> float:
    """F_hyd [N] on the AB piston (Eq. 3.8)."""
    return (
        p[0] * H[HYD_AREAS + 0]
        - p[1] * H[HYD_AREAS + 1]
        + 0.5 * p[2] * H[HYD_AREAS + 2]
        - 0.5 * p[3] * H[HYD_AREAS + 3]
    )


# ---------------------------------------------------------------------------------------------
# Force levels and switching loss
# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class ForceLevels:
    """The N_P^4 steady-state force levels, sorted by force (Eq. 3.9–3.11).

    ``commands[k]`` is the valve command (rail index per chamber A..D) of level k and
    ``forces_n[k]`` its steady-state force; level 0 is the lowest force.
    """

    forces_n: np.ndarray
    commands: np.ndarray

    @property
    def n_levels(self) -> int:
        return len(self.forces_n)

    def index_of(self, command: np.ndarray) -> int:
        """Level index of a valve command."""
        hits = np.flatnonzero(np.all(self.commands == np.asarray(command).reshape(1, -1), axis=1))
        if len(hits) != 1:
            raise ValueError(f"not a valve command of this actuator: {command!r}")
        return int(hits[0])


def command_codes(commands: np.ndarray, n_rails: int) -> np.ndarray:
    """The mixed-radix code ``Σ_i u_i n_rails^i`` of each valve command (rows of rail indices u_i,
    chamber A least significant): ``env_kernel.command_code`` for many commands at once."""
    commands = np.asarray(commands, dtype=np.int64)
    return commands @ (n_rails ** np.arange(commands.shape[-1], dtype=np.int64))


def level_code_table(commands: np.ndarray, n_rails: int) -> np.ndarray:
    """Lookup ``table[code] = level`` for the code (:func:`command_codes`) of a valve command;
    -1 for a code that is no row of ``commands``."""
    table = np.full(n_rails ** commands.shape[1], -1, dtype=np.int64)
    table[command_codes(commands, n_rails)] = np.arange(len(commands))
    return table


def force_levels(hp: HydraulicParams) -> ForceLevels:
    """Enumerate every valve command, compute ``Σ ± p_rail A`` and sort by force."""
    rails = hp.rails_pa
    # every command in mixed-radix order (chamber A the most significant digit, as
    # itertools.product would list them), built by array indexing rather than a Python loop
    combos = np.indices((hp.n_rails,) * N_CHAMBERS, dtype=np.int64).reshape(N_CHAMBERS, -1).T
    forces = (rails[combos] * (FORCE_SIGNS * hp.areas_m2)).sum(axis=1)
    order = np.argsort(forces, kind="stable")
    return ForceLevels(forces_n=forces[order], commands=combos[order])


def switching_energy(cmd_from: np.ndarray, cmd_to: np.ndarray, volumes_m3: np.ndarray, hp: HydraulicParams) -> float:
    """E_sh [J] of switching between two valve commands (Eq. 4.17, constant β = β0):
    ``Σ_i ½ V_i/β0 (p_rail[to_i] - p_rail[from_i])²``."""
    rails = hp.rails_pa
    dp = rails[np.asarray(cmd_to)] - rails[np.asarray(cmd_from)]
    return float(0.5 * np.sum(np.asarray(volumes_m3) * dp * dp) / (hp.bulk_modulus_bar * BAR))
