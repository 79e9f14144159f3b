"""Grey-box estimation of the CGB from a gait's swing (thesis §II-D, §III-B; docs/MODEL-MED.md §9).

The thesis fits m, m_H, a, φ1, φ2 (L = 1 m fixed) to the CGB angles of a swing with MATLAB's
``nlgreyest``, stating that the NRMSE is the criterion. Two departures, both deliberate:

* the criterion is Eq. 7 implemented explicitly,
  ``NRMSE(y, y_ref) = 1 - ‖y_ref - y‖ / ‖y_ref - mean(y_ref)‖``, as a least-squares fit of the two
  normalised residuals (so the cost is Σ_i (1 - NRMSE_i)²); ``nlgreyest``'s default criterion
  weights the prediction error by an estimated noise covariance instead;
* the mass scale is fixed: with u = 0 the trajectories depend only on m_H/m, a, φ1, φ2 (M, C, g
  and Eqs. 20-21 are linear in the masses), so the total 2m + m_H is set to the subject's mass
  and the ratio m_H/m is identified. The MED's effect scales with 1/mass, so the scale matters
  in control although it cannot be identified from a free swing.

Validation as Table III: predictions from the data state at 0 % and 50 % of the swing, not
frozen at heel strike, over the rest of the recorded swing at 100 Hz; the linear models
(λ = 0: linearised at the start state, λ = 0.5: halfway to the predicted heel-strike state, Eq. 8)
use forward Euler at dt = 0.01 s (Eqs. 28-32), the nonlinear model RK4 at 1 ms.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from exo_env.gait import load_gait
from exo_env.med import cgb as K
from exo_env.med.params import CgbParams, cgb_array, load_cgb, table1_bounds
from exo_env.med.state_map import RecordedSwing, recorded_swing

FIT_NAMES = ("mass_ratio", "a_m", "phi1_rad", "phi2_rad")


def nrmse(y: np.ndarray, y_ref: np.ndarray) -> float:
    """Eq. 7: 1 - ‖y_ref - y‖ / ‖y_ref - mean(y_ref)‖ (1 perfect, 0 as good as the mean)."""
    y, y_ref = np.asarray(y, dtype=np.float64), np.asarray(y_ref, dtype=np.float64)
    return float(1.0 - np.linalg.norm(y_ref - y) / np.linalg.norm(y_ref - y_ref.mean()))


def predict_nonlinear(x0: np.ndarray, P: np.ndarray, n: int, dt: float, h: float = 1e-3) -> np.ndarray:
    """States at 0, dt, ..., (n-1) dt of the free (u = 0) CGB, not frozen at heel strike."""
    out = np.empty((n, 4))
    x = np.array(x0, dtype=np.float64)
    sub = max(1, round(dt / h))
    out[0] = x
    for k in range(1, n):
        K.integrate(x, P, 0.0, 0.0, 0.0, dt / sub, sub)
        out[k] = x
    return out


def _f(x: np.ndarray, P: np.ndarray, u: float = 0.0) -> np.ndarray:
    a1, a2 = K.accel(x[0], x[1], x[2], x[3], P, 0.0, -u, 0.0)
    return np.array([x[2], x[3], a1, a2])


def linearise(x_lin: np.ndarray, P: np.ndarray, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A_c, B_u,c, B_aff,c) of ẋ ≈ A_c x + B_u,c u + B_aff,c at (x_lin, u = 0) (Eqs. 28-29), by
    central differences of the compiled right-hand side (truncation error ~ eps², ≈ 1e-12)."""
    A = np.empty((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = eps
        A[:, j] = (_f(x_lin + d, P) - _f(x_lin - d, P)) / (2 * eps)
    B = (_f(x_lin, P, eps) - _f(x_lin, P, -eps)) / (2 * eps)
    aff = _f(x_lin, P) - A @ x_lin
    return A, B, aff


def heel_strike_state(x0: np.ndarray, P: np.ndarray, t_max: float = 1.0) -> np.ndarray | None:
    """State at the nonlinear CGB's heel strike from x0 with u = 0 (None without one)."""
    status, x, _ = K.swing(x0, P, 0.0, t_max=t_max)
    return x if status == K.HEEL_STRIKE else None


def predict_linear(x0: np.ndarray, P: np.ndarray, n: int, dt: float, lam: float) -> np.ndarray:
    """Forward-Euler prediction x(k+1) = (I + dt A) x + dt B_aff (Eqs. 30-32) linearised at
    x_lin = (1 - λ) x0 + λ x_hs (Eq. 8); x_hs from the nonlinear CGB (x0 if it never lands)."""
    x_hs = heel_strike_state(x0, P) if lam else x0
    x_lin = (1 - lam) * x0 + lam * (x0 if x_hs is None else x_hs)
    A, _, aff = linearise(x_lin, P)
    Ad, bd = np.eye(4) + dt * A, dt * aff
    out = np.empty((n, 4))
    out[0] = x0
    for k in range(1, n):
        out[k] = Ad @ out[k - 1] + bd
    return out


def params_from_vector(v: Sequence[float], nominal: CgbParams, total_mass_kg: float) -> CgbParams:
    """CGB parameters from (m_H/m, a, φ1, φ2) with 2m + m_H = total_mass_kg."""
    ratio, a, f1, f2 = (float(q) for q in v)
    m = total_mass_kg / (2.0 + ratio)
    return nominal.replace(leg_mass_kg=m, hip_mass_kg=total_mass_kg - 2.0 * m, a_m=a, phi1_rad=f1, phi2_rad=f2)


def fit_bounds(initial: CgbParams) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of (m_H/m, a, φ1, φ2) from Table I: the ratio between the extreme mass bounds."""
    b = table1_bounds(initial)
    (mlo, mhi), (hlo, hhi) = b["leg_mass_kg"], b["hip_mass_kg"]
    lo = [hlo / mhi, b["a_m"][0], b["phi1_rad"][0], b["phi2_rad"][0]]
    hi = [hhi / mlo, b["a_m"][1], b["phi1_rad"][1], b["phi2_rad"][1]]
    return np.array(lo), np.array(hi)


def landing_bounds(initial: CgbParams) -> tuple[np.ndarray, np.ndarray]:
    """The relaxed bounds of the ``angles+landing`` fit: m_H/m in [1, 8], a as Table I,
    φ1, φ2 in [0, 0.5] rad."""
    lo, hi = fit_bounds(initial)
    return np.array([1.0, lo[1], 0.0, 0.0]), np.array([8.0, hi[1], 0.5, 0.5])


@dataclasses.dataclass(frozen=True)
class FitResult:
    params: CgbParams
    vector: np.ndarray  # (m_H/m, a, φ1, φ2)
    nrmse_theta1: float  # from 0 %, on the fitted samples
    nrmse_theta2: float
    criterion: str
    n_evaluations: int
    t_hs_s: float | None  # nonlinear landing of the fitted model from the first sample
    z_hs_m: float | None


def landing_without_torque(x0: np.ndarray, P: np.ndarray) -> tuple[float | None, float | None]:
    """(t_hs s, z_hs m) of the CGB ``P`` (L = 1 m) from x0 under u ≡ 0 within 1.5 s (1 ms RK4, the
    event located), or (None, None) without a heel strike (a fall)."""
    status, x, t = K.swing(x0, P, 0.0, t_max=1.5)
    if status != K.HEEL_STRIKE:
        return None, None
    return t, math.sin(x[0]) - math.sin(x[1])


def fit_cgb(
    t: np.ndarray,
    x: np.ndarray,
    total_mass_kg: float,
    initial: CgbParams | None = None,
    criterion: str = "angles",
    z_hs_m: float | None = None,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> FitResult:
    """Fit (m_H/m, a, φ1, φ2) to a swing: ``t`` (s, uniform, from 0), ``x`` (n, 4) CGB states
    (only the angles are fitted; the first state starts the simulation).

    ``criterion="angles"``: Eq. 7 for θ1 and θ2 (the thesis). ``"angles+landing"`` adds the
    heel-strike time (relative to the swing duration) and z_hs (relative to the recorded
    ``z_hs_m``) as residuals with weight 1 (docs/MODEL-MED.md §9)."""
    if criterion not in ("angles", "angles+landing"):
        raise ValueError(f"criterion must be 'angles' or 'angles+landing', got {criterion!r}")
    if criterion == "angles+landing" and z_hs_m is None:
        raise ValueError("criterion 'angles+landing' needs the recorded z_hs_m")
    initial = initial or load_cgb("kreuk2021_initial_guess")
    lo, hi = bounds if bounds is not None else fit_bounds(initial)
    dt = float(t[1] - t[0])
    n = len(t)
    ref = x[:, :2]
    scale = np.linalg.norm(ref - ref.mean(axis=0), axis=0)
    duration = float(t[-1])

    def residuals(v: np.ndarray) -> np.ndarray:
        P = cgb_array(params_from_vector(v, initial, total_mass_kg))
        y = predict_nonlinear(x[0], P, n, dt)[:, :2]
        r = ((y - ref) / scale).T.ravel()  # ‖r_i‖ = 1 - NRMSE_i (Eq. 7)
        if not np.all(np.isfinite(r)):
            r = np.full_like(r, 10.0)
        if criterion == "angles+landing":
            th, zh = landing_without_torque(x[0], P)
            extra = [2.0, 2.0] if th is None else [(th - duration) / duration, (zh - z_hs_m) / z_hs_m]
            r = np.concatenate([r, extra])
        return r

    v0 = np.clip([initial.hip_mass_kg / initial.leg_mass_kg, initial.a_m, initial.phi1_rad, initial.phi2_rad], lo, hi)
    sol = least_squares(
        residuals,
        v0,
        bounds=(lo, hi),
        x_scale=np.maximum(hi - lo, 1e-6),
        max_nfev=400,
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
    )
    params = params_from_vector(sol.x, initial, total_mass_kg)
    P = cgb_array(params)
    y = predict_nonlinear(x[0], P, n, dt)
    th, zh = landing_without_torque(x[0], P)
    return FitResult(
        params=params,
        vector=sol.x,
        nrmse_theta1=nrmse(y[:, 0], x[:, 0]),
        nrmse_theta2=nrmse(y[:, 1], x[:, 1]),
        criterion=criterion,
        n_evaluations=int(sol.nfev),
        t_hs_s=th,
        z_hs_m=zh,
    )


def table3(swing: RecordedSwing, params: CgbParams, dt: float = 0.01) -> dict[str, dict[str, float]]:
    """Table III layout: NRMSE of θ1 and θ2 predicted from the data state at 0 % and 50 % of the
    swing over the rest of the recorded swing, on a ``dt`` grid, for the linear models
    (λ = 0, 0.5) and the nonlinear model. Keys: model -> {"theta1_0", "theta1_50", ...}."""
    P = cgb_array(params)
    t_grid = np.arange(0.0, swing.duration_s + 1e-9, dt)
    data = np.column_stack([np.interp(t_grid, swing.t, swing.x[:, j]) for j in range(4)])
    out: dict[str, dict[str, float]] = {}
    for name, fn in (
        ("lin λ=0", lambda x0, n: predict_linear(x0, P, n, dt, 0.0)),
        ("lin λ=0.5", lambda x0, n: predict_linear(x0, P, n, dt, 0.5)),
        ("nonlin", lambda x0, n: predict_nonlinear(x0, P, n, dt)),
    ):
        row = {}
        for pct, k0 in (("0", 0), ("50", round(0.5 * (len(t_grid) - 1)))):
            ref = data[k0:]
            y = fn(ref[0], len(ref))
            row[f"theta1_{pct}"] = nrmse(y[:, 0], ref[:, 0])
            row[f"theta2_{pct}"] = nrmse(y[:, 1], ref[:, 1])
        out[name] = row
    return out


def lambda_opt(
    x0: np.ndarray, P: np.ndarray, dt: float = 0.01, grid: np.ndarray | None = None
) -> tuple[float, np.ndarray]:
    """Appendix C: the λ maximising NRMSE θ1 + NRMSE θ2 (J3, Eq. 33 with the sign of a
    maximisation) of the linear prediction against the nonlinear CGB from x0, up to the
    nonlinear model's heel strike. Returns (λ_opt, the criterion over the grid)."""
    grid = np.round(np.arange(0.0, 1.0 + 1e-9, 0.01), 2) if grid is None else grid
    status, _, t_hs = K.swing(x0, P, 0.0, t_max=1.5)
    if status != K.HEEL_STRIKE:
        raise ValueError("the nonlinear CGB does not land from this state (no reference horizon)")
    n = int(t_hs / dt) + 1
    ref = predict_nonlinear(x0, P, n, dt)
    x_hs = heel_strike_state(x0, P)
    score = np.empty(len(grid))
    for i, lam in enumerate(grid):
        x_lin = (1 - lam) * x0 + lam * x_hs
        A, _, aff = linearise(x_lin, P)
        Ad, bd = np.eye(4) + dt * A, dt * aff
        y = np.empty((n, 4))
        y[0] = x0
        for k in range(1, n):
            y[k] = Ad @ y[k - 1] + bd
        score[i] = nrmse(y[:, 0], ref[:, 0]) + nrmse(y[:, 1], ref[:, 1])
    return float(grid[int(np.argmax(score))]), score


def format_table3(title: str, table: dict[str, dict[str, float]]) -> str:
    lines = [title, "| model | θ1 at 0 % | θ1 at 50 % | θ2 at 0 % | θ2 at 50 % |", "|---|---:|---:|---:|---:|"]
    for name, r in table.items():
        lines.append(
            f"| {name} | {r['theta1_0']:.2f} | {r['theta1_50']:.2f} | {r['theta2_0']:.2f} | {r['theta2_50']:.2f} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="exo fit-cgb", description="grey-box estimation of the CGB from a gait's swing")
    p.add_argument("--gait", default="opensim_subject01", help="shipped gait name or gait CSV path")
    p.add_argument("--criterion", default="angles", choices=["angles", "angles+landing"])
    p.add_argument("--out", help="write the fitted parameters to this YAML file")
    args = p.parse_args(argv)
    swing = recorded_swing(load_gait(args.gait))
    print(
        f"gait {swing.gait}: swing {swing.duration_s:.3f} s from toe-off, {len(swing.t)} samples; "
        f"c_hip {swing.c_hip_m:+.4f} m; total mass fixed to {swing.subject_mass_kg:.1f} kg; criterion {args.criterion}"
    )
    bounds = None
    if args.criterion == "angles+landing":
        bounds = landing_bounds(load_cgb("kreuk2021_initial_guess"))
        print("bounds relaxed for the landing fit: m_H/m in [1, 8], φ1, φ2 in [0, 0.5] rad (docs/MODEL-MED.md §9)")
    res = fit_cgb(swing.t, swing.x, swing.subject_mass_kg, criterion=args.criterion, z_hs_m=swing.z_hs_m, bounds=bounds)
    q = res.params
    print(
        f"fitted: m = {q.leg_mass_kg:.3f} kg, m_H = {q.hip_mass_kg:.3f} kg (m_H/m = {res.vector[0]:.3f}), "
        f"a = {q.a_m:.4f} m, φ1 = {q.phi1_rad:.4f} rad, φ2 = {q.phi2_rad:.4f} rad ({res.n_evaluations} evaluations)"
    )
    lo, hi = bounds if bounds is not None else fit_bounds(load_cgb("kreuk2021_initial_guess"))
    at = [FIT_NAMES[i] for i in range(4) if min(res.vector[i] - lo[i], hi[i] - res.vector[i]) < 1e-6 * (hi[i] - lo[i])]
    if at:
        print(f"on a bound: {', '.join(at)}")
    land = "no heel strike" if res.t_hs_s is None else f"t_hs {res.t_hs_s:.3f} s, z_hs {res.z_hs_m:.4f} m"
    print(f"fitted model from toe-off, u = 0: {land} (recorded {swing.duration_s:.3f} s, {swing.z_hs_m:.4f} m)")
    print()
    print(format_table3(f"NRMSE (Eq. 7), fitted model, {swing.gait}:", table3(swing, q)))
    print()
    print(
        format_table3(
            f"NRMSE (Eq. 7), Table II (kreuk2021_table2), {swing.gait}:", table3(swing, load_cgb("kreuk2021_table2"))
        )
    )
    if args.out:
        import yaml

        header = (
            f"# CGB fitted to the swing of {swing.gait} by exo fit-cgb (criterion {args.criterion}, Eq. 7,\n"
            f"# total mass fixed to {swing.subject_mass_kg} kg); NRMSE θ1/θ2 from 0 %: "
            f"{res.nrmse_theta1:.3f}/{res.nrmse_theta2:.3f}\n"
        )
        Path(args.out).write_text(header + yaml.safe_dump(q.to_dict(), sort_keys=False))
        print(f"wrote {args.out}")
    return 0
