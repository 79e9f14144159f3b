"""Force switching algorithms FSA1/FSA2 (thesis Eq. 4.8–4.9, 4.17–4.19, flowchart Fig. 4.6).

References: hand-made level tables whose answers are worked out by hand in the comments, an
independent plain-Python transcription of the FSA2 flowchart, and the environment's own
switching-loss function with chamber volumes written out from the cylinder geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.fsa import (
    chamber_volumes_at_knee,
    fsa1,
    fsa2,
    hydraulic_arrays,
    nearest_level,
    switching_energies,
)
from exo_env.plant.hydraulics import HydraulicParams, force_levels, level_code_table, switching_energy
from exo_env.plant.transmission import TransmissionParams, transmission_np

# A small hand-made level table [N], sorted; indices 0..5.
FORCES = np.array([-300.0, -100.0, 0.0, 50.0, 120.0, 400.0])


def fsa2_flowchart(f_ref, forces, k_prev, band, e_sh):
    """FSA2 transcribed from the thesis's flowchart description (independent of the compiled code)."""
    n = len(forces)
    err = [abs(f_ref - f) for f in forces]
    nearest = min(range(n), key=lambda k: (err[k], k))
    below = [k for k in range(n) if f_ref - band < forces[k] < f_ref]
    above = [k for k in range(n) if f_ref < forces[k] < f_ref + band]
    below_candidates = below + ([nearest] if nearest not in below else [])  # the nearest is always a candidate
    energy_key = lambda k: (e_sh[k], err[k], k)  # noqa: E731
    k_minus = min(below_candidates, key=energy_key)
    k_plus = min(above, key=energy_key) if above else k_prev  # no candidate: the previous level
    candidates = [k_prev, k_minus, k_plus]  # smallest force error; ties in this order
    best = min(range(3), key=lambda i: (err[candidates[i]], i))
    return candidates[best]


# ------------------------------------------------------------------------------------------ FSA1
def test_fsa1_without_penalty_is_the_nearest_level():
    assert fsa1(60.0, FORCES, 0, 0.0) == 3  # |60-50| = 10 is the smallest error
    assert fsa1(-1000.0, FORCES, 3, 0.0) == 0  # below the table: the lowest level
    assert fsa1(1e4, FORCES, 0, 0.0) == 5


def test_fsa1_penalty_keeps_the_previous_level_until_the_gain_exceeds_w():
    # previous level 2 (0 N), reference 60 N: staying costs 60, moving to level 3 costs 10 + W
    assert fsa1(60.0, FORCES, 2, 49.0) == 3
    assert fsa1(60.0, FORCES, 2, 51.0) == 2
    # exactly equal cost (10 + 50 = 60): the previous level wins the tie
    assert fsa1(60.0, FORCES, 2, 50.0) == 2


def test_fsa1_ties_prefer_previous_then_lower_index():
    # 25 N is midway between level 2 (0 N) and level 3 (50 N)
    assert fsa1(25.0, FORCES, 0, 0.0) == 2  # neither is the previous level: the lower index
    assert fsa1(25.0, FORCES, 3, 0.0) == 3  # the previous level wins
    assert fsa1(25.0, FORCES, -1, 0.0) == 2  # no previous level at all
    assert nearest_level(25.0, FORCES, 3) == 3 and nearest_level(25.0, FORCES, -1) == 2


# ------------------------------------------------------------------------------------------ FSA2
def test_fsa2_empty_band_takes_the_nearest_level():
    e_sh = np.array([0.4, 0.3, 0.0, 0.2, 0.1, 0.5])  # from the previous level 2
    # F* = 250, F_b = 50: no level in (200, 250) or (250, 300); nearest is 120 N (error 130 < 150)
    assert fsa2(250.0, FORCES, 2, 50.0, e_sh) == 4
    # F* = 10, F_b = 5: band empty; the nearest is the previous level itself (0 N)
    assert fsa2(10.0, FORCES, 2, 5.0, e_sh) == 2


def test_fsa2_full_band_trades_force_error_for_switching_energy():
    # previous level 2 (0 N, E_sh = 0 to itself), F* = 60, band covers every level:
    # k- = least energy below = 2 (the previous level), k+ = least energy above = 5 (0.1 J < 0.5 J)
    # -> errors: prev 60, k- 60, k+ 340 -> stays at 0 N although 50 N is much nearer (FSA1: level 3)
    e_sh = np.array([0.4, 0.3, 0.0, 0.2, 0.5, 0.1])
    assert fsa2(60.0, FORCES, 2, 1000.0, e_sh) == 2
    assert fsa1(60.0, FORCES, 2, 0.0) == 3
    # previous level 0 (-300 N): k- = 0 (0 J), k+ = 4 (0.1 J, 120 N) -> errors 360, 360, 60 -> level 4,
    # not the nearest level 3 (50 N), which costs more energy to reach
    e_sh = np.array([0.0, 0.3, 0.2, 0.4, 0.1, 0.5])
    assert fsa2(60.0, FORCES, 0, 1000.0, e_sh) == 4


def test_fsa2_partial_band_and_energy_ties():
    # F* = 100, F_b = 150: below (-50, 100): levels 2 (0 N), 3 (50 N); above (100, 250): level 4 (120 N)
    # nearest = 4 joins the below candidates; equal energies 0.2 for 3 and 4 -> smaller error (4: 20 N) wins
    e_sh = np.array([0.9, 0.0, 0.3, 0.2, 0.2, 0.9])  # previous level 1 (-100 N)
    assert fsa2(100.0, FORCES, 1, 150.0, e_sh) == 4
    # make level 3 the cheapest below: k- = 3, k+ = 4 -> errors prev 200, 50, 20 -> level 4
    e_sh = np.array([0.9, 0.0, 0.3, 0.1, 0.2, 0.9])
    assert fsa2(100.0, FORCES, 1, 150.0, e_sh) == 4
    # F* = 85 (equidistant from 50 N and 120 N): k- = 3 (0.1 J), k+ = 4 -> tie on error, k- wins
    assert fsa2(85.0, FORCES, 1, 150.0, e_sh) == 3


def test_fsa2_matches_the_flowchart_transcription_on_random_cases():
    rng = np.random.default_rng(0)
    table = force_levels(HydraulicParams()).forces_n
    for _ in range(3000):
        forces = np.sort(rng.choice([table, rng.uniform(-1000, 1000, 16)], p=[0.5, 0.5]))
        k_prev = int(rng.integers(len(forces)))
        e_sh = rng.uniform(0.0, 1.0, len(forces))
        e_sh[k_prev] = 0.0
        if rng.random() < 0.3:  # exact energy ties
            e_sh = np.round(e_sh * 3) / 3
            e_sh[k_prev] = 0.0
        f_ref = float(rng.uniform(-1200, 1400)) if rng.random() < 0.8 else float(forces[rng.integers(len(forces))])
        band = float(rng.choice([0.0, 50.0, 250.0, 600.0, 5000.0]))
        expected = fsa2_flowchart(f_ref, list(forces), k_prev, band, list(e_sh))
        assert fsa2(f_ref, forces, k_prev, band, e_sh) == expected, (f_ref, k_prev, band)


def test_fsa2_with_zero_band_equals_fsa1_without_penalty():
    rng = np.random.default_rng(1)
    table = force_levels(HydraulicParams()).forces_n
    for _ in range(5000):
        k_prev = int(rng.integers(16))
        e_sh = rng.uniform(0.0, 1.0, 16)
        e_sh[k_prev] = 0.0
        # references anywhere, exactly on levels and exactly midway between neighbours (ties)
        pick = rng.random()
        if pick < 0.6:
            f_ref = float(rng.uniform(-1500, 1500))
        elif pick < 0.8:
            f_ref = float(table[rng.integers(16)])
        else:
            j = int(rng.integers(15))
            f_ref = float(0.5 * (table[j] + table[j + 1]))
        assert fsa2(f_ref, table, k_prev, 0.0, e_sh) == fsa1(f_ref, table, k_prev, 0.0)


# ----------------------------------------------------------------------------- switching energy
def test_switching_energies_match_eq_4_17_and_the_environment():
    hp = HydraulicParams()
    levels = force_levels(hp)
    tp = TransmissionParams()
    T = tp.to_array(hp.stroke_ab_m)
    H, rails, beta0 = hydraulic_arrays(hp)
    for psi_deg in (110.0, 150.0, 160.0, 182.0):
        psi = math.radians(psi_deg)
        vol = np.zeros(4)
        chamber_volumes_at_knee(psi, T, H, vol)
        # volumes from the cylinder geometry (docs/MODEL.md §2): z2 = z1/2
        z1 = float(transmission_np(np.array([psi]), T)[0][0])
        v0 = hp.dead_volume_m3
        expected_vol = [
            v0 + hp.area_a_m2 * z1,
            v0 + hp.area_b_m2 * (hp.stroke_ab_m - z1),
            v0 + hp.area_c_m2 * z1 / 2,
            v0 + hp.area_d_m2 * (hp.stroke_cd_m - z1 / 2),
        ]
        np.testing.assert_allclose(vol, expected_vol, rtol=1e-12)
        for k_prev in (0, 6, 15):
            out = np.zeros(16)
            switching_energies(k_prev, levels.commands, rails, vol, beta0, out)
            ref = [switching_energy(levels.commands[k_prev], levels.commands[k], vol, hp) for k in range(16)]
            np.testing.assert_allclose(out, ref, rtol=1e-12)
            assert out[k_prev] == 0.0
    # magnitude check by hand: chamber A alone, 1 atm -> 200 bar, ½ V Δp²/β0
    vol = np.array([4e-6, 1e-6, 1e-6, 1e-6])
    cmd = np.array([[0, 0, 0, 0], [1, 0, 0, 0]])
    out = np.zeros(2)
    switching_energies(0, cmd, rails, vol, beta0, out)
    assert out[1] == pytest.approx(0.5 * 4e-6 * (200e5 - 1.01325e5) ** 2 / 14000e5, rel=1e-12)


def test_level_code_table_inverts_the_commands():
    for n_rails in (2, 3):
        levels = force_levels(HydraulicParams().with_rails(n_rails))
        table = level_code_table(levels.commands, n_rails)
        for k, cmd in enumerate(levels.commands):
            code = sum(int(c) * n_rails**i for i, c in enumerate(cmd))
            assert table[code] == k
        assert np.all(table >= 0)
