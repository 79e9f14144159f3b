"""Hydraulics: force levels, fluid model, orifices and the valve step response (docs/MODEL.md §2)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from exo_env.params import ConfigError
from exo_env.plant.hydraulics import (
    BAR,
    HYD_TDEAD,
    HYD_TRAMP,
    HydraulicParams,
    bulk_modulus,
    bulk_modulus_np,
    chamber_pressure_step,
    chamber_volumes,
    fluid_state,
    force_levels,
    hydraulic_force,
    log_specific_volume,
    orifice_flow,
    ramp_openings,
    stored_energy_density,
    switching_energy,
)


def ramp_all(y: np.ndarray, command: np.ndarray, h: float, H: np.ndarray) -> np.ndarray:
    """Ramp every chamber's openings one step toward ``command``; returns the mean openings."""
    y_mean = np.empty_like(y)
    for i in range(y.shape[0]):
        ramp_openings(y[i], int(command[i]), h / H[HYD_TRAMP], y_mean[i])
    return y_mean


def settle(hp: HydraulicParams, command: np.ndarray, z1: float, t_end: float = 0.02, h: float = 2.5e-4) -> np.ndarray:
    """Simulate the four chambers (piston fixed at z1) from LP until t_end under ``command``."""
    H, rails = hp.to_array(), hp.rails_pa
    vol = np.empty(4)
    chamber_volumes(z1, H, vol)
    y = np.zeros((4, hp.n_rails))
    y[:, 0] = 1.0
    p = np.full(4, rails[0])
    flows, work = np.empty(hp.n_rails), np.empty(hp.n_rails)
    fluid = [log_specific_volume(x, H) for x in p]
    t = 0.0
    while t < t_end:
        y_mean = ramp_all(y, command, h, H) if t + 0.5 * h >= H[HYD_TDEAD] else y.copy()
        for i in range(4):
            p[i], *fluid[i] = chamber_pressure_step(p[i], *fluid[i], vol[i], 0.0, y_mean[i], rails, h, H, flows, work)
        t += h
    return p


@pytest.mark.parametrize("n_rails", [2, 3])
def test_steady_state_forces_equal_pressure_area_sums(n_rails: int) -> None:
    hp = HydraulicParams().with_rails(n_rails)
    levels = force_levels(hp)
    assert levels.n_levels == n_rails**4
    assert np.all(np.diff(levels.forces_n) >= 0)
    # analytic: F = p_A A_A - p_B A_B + ½ p_C A_C - ½ p_D A_D with rail pressures
    rails = np.linspace(hp.rail_pressures_bar[0], hp.rail_pressures_bar[-1], n_rails) * BAR
    a = hp.areas_m2
    analytic = sorted(
        rails[c[0]] * a[0] - rails[c[1]] * a[1] + 0.5 * rails[c[2]] * a[2] - 0.5 * rails[c[3]] * a[3]
        for c in itertools.product(range(n_rails), repeat=4)
    )
    np.testing.assert_allclose(levels.forces_n, analytic, rtol=1e-12)
    # the simulated chambers settle on the rail pressures, hence on these forces
    H = hp.to_array()
    for k in (0, levels.n_levels // 3, levels.n_levels - 1):
        p = settle(hp, levels.commands[k], z1=0.03)
        assert hydraulic_force(p, H) == pytest.approx(levels.forces_n[k], abs=0.05)


def test_thesis_default_spectrum_and_uniform_area_variant() -> None:
    default = force_levels(HydraulicParams.load("default"))
    steps = np.diff(default.forces_n)
    assert steps.max() / steps.min() > 1.5  # Table 3.1 areas: non-uniform (2.29:1 ratio)
    uniform = force_levels(HydraulicParams.load("uniform_areas"))
    np.testing.assert_allclose(np.diff(uniform.forces_n), np.diff(uniform.forces_n).mean(), rtol=1e-9)
    # level 0 is all bore sides low and rod sides high (lowest force), the top level the converse
    assert tuple(default.commands[0]) == (0, 1, 0, 1)
    assert tuple(default.commands[-1]) == (1, 0, 1, 0)


def test_bulk_modulus_matches_eq_3_3_and_limits() -> None:
    hp = HydraulicParams()
    H = hp.to_array()
    p = np.geomspace(0.05, 400, 60) * BAR
    np.testing.assert_allclose([bulk_modulus(x, H) for x in p], bulk_modulus_np(p, hp), rtol=1e-10)
    # no air, no pressure slope: constant β0
    pure = hp.replace(air_content=0.0, bulk_modulus_slope=1e-9).to_array()
    assert bulk_modulus(150 * BAR, pure) == pytest.approx(hp.bulk_modulus_bar * BAR, rel=1e-6)
    # at low pressure the air's compliance dominates: β ≈ κ p v / (α (p0/p)^(1/κ)), with the
    # mixture's specific volume v = 1 - α + α (p0/p)^(1/κ) (oil taken as rigid)
    p_low = 0.05 * BAR
    air = 0.002 * (1 * BAR / p_low) ** (1 / 1.4)
    assert bulk_modulus(p_low, H) == pytest.approx(1.4 * p_low * (1 - 0.002 + air) / air, rel=0.01)
    # stored energy with constant β is ½ p²/β0 (the switching-loss formula, Eq. 4.17)
    pure_params = hp.replace(air_content=0.0, bulk_modulus_slope=1e-9)
    e = stored_energy_density(200 * BAR, pure_params, p_ref=0.0 + 1e-3)
    assert e == pytest.approx(0.5 * (200 * BAR) ** 2 / (hp.bulk_modulus_bar * BAR), rel=1e-5)


def test_orifice_laminar_transition_is_smooth_and_odd() -> None:
    H = HydraulicParams().to_array()
    ptr = 0.5 * BAR
    gain = 1.5 / 60e3 / math.sqrt(35 * BAR)
    for dp in (ptr, 2 * ptr, 100 * BAR):
        assert orifice_flow(dp, 1.0, H)[0] == pytest.approx(gain * math.sqrt(dp), rel=1e-12)
    below, above = orifice_flow(ptr * (1 - 1e-9), 1.0, H), orifice_flow(ptr * (1 + 1e-9), 1.0, H)
    assert below[0] == pytest.approx(above[0], rel=1e-6)
    assert below[1] == pytest.approx(above[1], rel=1e-6)
    for dp in np.linspace(-3 * ptr, 3 * ptr, 31):
        q, dq = orifice_flow(dp, 0.7, H)
        assert orifice_flow(-dp, 0.7, H)[0] == pytest.approx(-q)
        assert np.isfinite(dq) and dq > 0
    # Q_nom at p_nom
    assert orifice_flow(35 * BAR, 1.0, H)[0] == pytest.approx(1.5 / 60e3, rel=1e-12)


@pytest.mark.parametrize("dead_volume", [2e-7, 1e-6, 5e-6])
@pytest.mark.parametrize("z1", [0.0, 0.0896])
def test_step_response_dead_time_and_settling(dead_volume: float, z1: float) -> None:
    """Nothing moves during the dead time; 95 % of the rail within the thesis's 6.6 ms."""
    hp = HydraulicParams().replace(dead_volume_m3=dead_volume)
    H, rails = hp.to_array(), hp.rails_pa
    h = 1e-5
    vol = np.empty(4)
    chamber_volumes(z1, H, vol)
    flows, work = np.empty(2), np.empty(2)
    for up in (True, False):
        start = 0 if up else 1
        y = np.zeros((4, 2))
        y[:, start] = 1.0
        p = np.full(4, rails[start])
        target = rails[start] + 0.95 * (rails[1 - start] - rails[start])
        reached = np.full(4, np.nan)
        cmd = np.full(4, 1 - start)
        fluid = [log_specific_volume(x, H) for x in p]
        t = 0.0
        while t < 0.012 and np.isnan(reached).any():
            y_mean = ramp_all(y, cmd, h, H) if t + 0.5 * h >= H[HYD_TDEAD] else y.copy()
            for i in range(4):
                p_new, *fluid[i] = chamber_pressure_step(
                    p[i], *fluid[i], vol[i], 0.0, y_mean[i], rails, h, H, flows, work
                )
                if t + h < H[HYD_TDEAD] - 1e-12:
                    assert p_new == pytest.approx(rails[start], abs=1.0)  # dead time: no change
                p[i] = p_new
                if np.isnan(reached[i]) and (p_new >= target if up else p_new <= target):
                    reached[i] = t + h
            t += h
        assert np.all(reached > H[HYD_TDEAD])
        assert np.all(reached <= 6.6e-3), f"95 % rise times {reached * 1e3} ms"


def test_switching_energy_formula() -> None:
    hp = HydraulicParams()
    v = np.array([1e-6, 2e-6, 3e-6, 4e-6])
    dp = (200 - 1.01325) * BAR
    e = switching_energy(np.array([0, 0, 1, 1]), np.array([1, 0, 0, 1]), v, hp)
    assert e == pytest.approx(0.5 * (1e-6 + 3e-6) * dp**2 / (14000 * BAR))
    assert switching_energy(np.array([1, 0, 1, 0]), np.array([1, 0, 1, 0]), v, hp) == 0.0


def test_bad_hydraulic_configuration_names_the_key(tmp_path) -> None:
    bad = tmp_path / "h.yaml"
    bad.write_text("area_a_m2: -1.0\n")
    with pytest.raises(ConfigError, match="area_a_m2"):
        HydraulicParams.from_yaml(bad)
    bad.write_text("area_q_m2: 1.0\n")
    with pytest.raises(ConfigError, match="area_q_m2"):
        HydraulicParams.from_yaml(bad)
    bad.write_text("rail_pressures_bar: [200, 1]\n")
    with pytest.raises(ConfigError, match="rail_pressures_bar"):
        HydraulicParams.from_yaml(bad)
    with pytest.raises(ConfigError, match="pressure_rails"):
        HydraulicParams().with_rails(1)


def test_fluid_table_matches_the_formula_and_is_self_consistent() -> None:
    """The hot loop's tabulated ln v(p), 1/β(p) agree with Eq. 3.3 over the whole range, and its
    1/β is the derivative of its ln v (finite differences)."""
    hp = HydraulicParams()
    H = hp.to_array()
    for p in np.geomspace(hp.min_pressure_bar * BAR * 1.0001, 1500 * BAR, 3001):
        lv_t, ib_t = fluid_state(p, H)
        lv_f, ib_f = log_specific_volume(p, H)
        assert abs(lv_t - lv_f) < 1e-11
        assert ib_t == pytest.approx(ib_f, rel=1e-7)
        assert ib_t == pytest.approx(1.0 / float(bulk_modulus_np(p, hp)), rel=1e-7)
    p, dp = 50 * BAR, 1.0
    slope = -(fluid_state(p + dp, H)[0] - fluid_state(p - dp, H)[0]) / (2 * dp)
    assert slope == pytest.approx(fluid_state(p, H)[1], rel=1e-6)
    # outside the table the formula takes over
    assert fluid_state(3000 * BAR, H) == log_specific_volume(3000 * BAR, H)
