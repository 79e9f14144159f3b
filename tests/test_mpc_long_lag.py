"""The force-lag model of ``mpc-long``: the compression's first moment against an ODE, the
period model with the lag against a closed form, and the model against the simulator's step
response."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from baselines.mpc_long import MPCLongController
from baselines.mpc_long_lag import (
    compression_moment,
    derive_force_lag,
    first_moment,
    force_step_response,
    lag_response,
    operating_points,
)
from exo_env.env import KneeExoEnv
from exo_env.plant.hydraulics import BAR, HydraulicParams, bulk_modulus_np
from exo_env.plant.period_model import P_J, P_K, P_MREQ, P_R, T_A, T_B, period_models
from exo_env.plant.trajectory import build_gait_table


@pytest.mark.parametrize("p0_bar, p1_bar", [(1.01325, 200.0), (200.0, 1.01325), (1.01325, 100.5)])
def test_compression_moment_equals_the_integrated_pressure_ode(p0_bar, p1_bar):
    """∫ (p1 - p) dt / (p1 - p0) of dp/dt = β(p)/V · K √|p1 - p| sign(p1 - p), integrated in time."""
    hp = HydraulicParams()
    v = 3.0e-6
    k = hp.nominal_flow_l_min / 60e3 / math.sqrt(hp.nominal_pressure_drop_bar * BAR)
    p0, p1 = p0_bar * BAR, p1_bar * BAR
    sign = 1.0 if p1 > p0 else -1.0

    def rhs(_t, y):
        p = y[0]
        gap = max(sign * (p1 - p), 0.0)
        return [sign * float(bulk_modulus_np(p, hp)) / v * k * math.sqrt(gap), (p1 - p) / (p1 - p0)]

    sol = solve_ivp(rhs, (0.0, 0.02), [p0, 0.0], method="LSODA", rtol=1e-10, atol=[1e-3, 1e-14])
    expected = sol.y[1, -1]
    assert compression_moment(v, p0, p1, hp) == pytest.approx(expected, rel=2e-3)


def test_the_shipped_lag_is_dead_time_plus_half_ramp_and_a_sub_millisecond_lag():
    lag = derive_force_lag(HydraulicParams.load("default"))
    assert lag.dead_s == pytest.approx(0.002 + 0.0005)
    assert 0.2e-3 < lag.tau_s < 1.0e-3
    assert lag.empty_s < lag.fill_s  # at constant areas the filling is the slower (√ orifice, β)


def _pure_inertia_response(f_old, f_new, ts, dead, tau, r, j, m_req):
    """(e, ė) at Ts of J ë = r F_act - M_req from rest, F_act = F_old until τ_d, then the lag."""
    L = ts - dead
    dec = 1.0 - math.exp(-L / tau)
    imp = f_old * dead + f_new * L + (f_old - f_new) * tau * dec  # ∫ F_act dt
    mom = f_old * (ts * dead - dead**2 / 2) + f_new * L**2 / 2 + (f_old - f_new) * tau * (L - tau * dec)
    return np.array([(r * mom - m_req * ts**2 / 2) / j, (r * imp - m_req * ts) / j])


def test_period_model_with_the_lag_matches_the_closed_form():
    j, r, m_req, h, m, dead, tau = 0.45, 0.08, 12.0, 5e-4, 20, 5, 4.2e-4
    mid = np.zeros((m, 10))
    mid[:, P_K], mid[:, P_J], mid[:, P_R], mid[:, P_MREQ] = 0.0, j, r, m_req
    row = period_models(mid, h, m, dead, tau)[0]
    for f_old, f_new in ((300.0, -500.0), (0.0, 1000.0)):
        pred = row[T_A : T_A + 2] * f_old + row[T_B : T_B + 2] * f_new + row[8:10]
        expected = _pure_inertia_response(f_old, f_new, m * h, dead * h, tau, r, j, m_req)
        np.testing.assert_allclose(pred, expected, rtol=1e-9, atol=1e-15)
    with pytest.raises(ValueError, match="unsettled"):
        period_models(mid, h, m, dead, 2e-3)  # 7 ms of a 2 ms lag: e^-3.5 of the step left


def test_force_lag_excludes_a_separate_dead_time():
    with pytest.raises(ValueError, match="dead_time_s"):
        MPCLongController(force_lag=True, dead_time_s=0.002)
    with pytest.raises(ValueError, match="force_lag"):
        MPCLongController(force_lag="yes")


def test_the_lag_model_matches_the_simulated_step_response():
    """The simulator's force after a command step (fine control period, stance and swing, up and
    down, one and four chambers): the response's first moment within 0.5 ms of τ_d + τ_f
    (measured 2.64-3.40 ms against 2.92) and its shape within 0.2 RMS of the model."""
    d = KneeExoEnv().describe()
    lag = derive_force_lag(d.hydraulics)
    table = build_gait_table(d.gait, d.leg)
    for label, frac, a, b in operating_points(2):
        t, f = force_step_response(table, d.hydraulics, d.transmission, d.leg, frac * table.period_s, a, b, dt_s=2e-4)
        m1, y = first_moment(t, f)
        window = (t > 0.0) & (t <= 0.008)
        rms = float(np.sqrt(np.mean((y[window] - lag_response(t, lag)[window]) ** 2)))
        assert abs(m1 - lag.delay_s) <= 0.5e-3, (label, m1)
        assert rms <= 0.2, (label, rms)
