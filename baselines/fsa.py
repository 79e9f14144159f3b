"""Force switching algorithms: from a continuous force reference F* to a discrete force level.

Both are compiled (numba) and work on the sorted force-level table of the environment
(``EnvDescription.force_levels``: ``forces_n[k]`` [N], ``commands[k]`` the valve command of
level k, level 0 the lowest force). Level indices are 0-based here (the thesis counts from 1).

FSA1 (thesis Eq. 4.8–4.9): the level nearest to F*, with a penalty ``W`` [N] for leaving the
previous level::

    k = argmin_k |F* - F[k]| + W [k != k_prev]

FSA2 (thesis Eq. 4.18–4.19 and the flowchart of Fig. 4.6): inside the band F* ± F_b, the
least-switching-energy level below F* and the least-switching-energy level above F* are the
candidates, next to the previous level; of these three the one with the smallest force error is
taken::

    S-  = {k : F* - F_b < F[k] < F*} ∪ {nearest level}   (the nearest is always a candidate)
    S+  = {k : F* < F[k] < F* + F_b}
    k-  = argmin_{S-} E_sh(k_prev, k),   k+ = argmin_{S+} E_sh(k_prev, k)   (k_prev if S+ is empty)
    k   = argmin_{k in (k_prev, k-, k+)} |F* - F[k]|

Because the nearest level always sits in S-, F_b = 0 gives exactly FSA1 with W = 0.

Ties (exact equality of the compared quantities) are broken the same way everywhere, so that
FSA2(F_b = 0) and FSA1(W = 0) agree bit for bit: in a force-error comparison the previous level
wins, then the lower index (FSA2: then k-, then k+); in an energy comparison the smaller force
error wins, then the lower index.

E_sh (thesis Eq. 4.17, constant β = β0): ``E_sh(x→y) = Σ_i ½ V_i/β0 (p[u_y(i)] - p[u_x(i)])²``
with the chamber volumes V_i at the measured knee angle (``chamber_volumes_at_knee``).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from exo_env.env import EnvDescription
from exo_env.plant.hydraulics import HydraulicParams, chamber_volumes, level_code_table
from exo_env.plant.transmission import transmission

FSA_KINDS = ("fsa1", "fsa2")


@numba.njit(cache=True)
def chamber_volumes_at_knee(psi: float, T: np.ndarray, H: np.ndarray, out: np.ndarray) -> None:
    """Chamber volumes V_A..V_D [m³] at knee angle ψ [rad] (z1 from the transmission, z2 = z1/2).

    ``T`` = ``TransmissionParams.to_array(stroke_ab_m)``, ``H`` = ``HydraulicParams.to_array()``.
    """
    z1, _ = transmission(psi, T)  # z1: AB piston position [m]
    chamber_volumes(z1, H, out)


@numba.njit(cache=True)
def switching_energies(
    k_prev: int,
    commands: np.ndarray,
    rails_pa: np.ndarray,
    volumes_m3: np.ndarray,
    beta0_pa: float,
    out: np.ndarray,
) -> None:
    """``out[k]`` = E_sh(k_prev → k) [J] for every level k (Eq. 4.17, β = β0 [Pa])."""
    n_levels, n_chambers = commands.shape
    for k in range(n_levels):
        e = 0.0
        for i in range(n_chambers):
            dp = rails_pa[commands[k, i]] - rails_pa[commands[k_prev, i]]
            e += volumes_m3[i] * dp * dp
        out[k] = 0.5 * e / beta0_pa


@numba.njit(cache=True)
def nearest_level(f_ref: float, forces: np.ndarray, k_prev: int) -> int:
    """The level whose force is nearest to ``f_ref`` [N]; ties: the previous level, then the lower index."""
    best = -1
    best_err = np.inf
    if 0 <= k_prev < forces.shape[0]:
        best, best_err = k_prev, abs(f_ref - forces[k_prev])
    for k in range(forces.shape[0]):
        err = abs(f_ref - forces[k])
        if err < best_err:
            best, best_err = k, err
    return best


@numba.njit(cache=True)
def fsa1(f_ref: float, forces: np.ndarray, k_prev: int, w_n: float) -> int:
    """FSA1 (Eq. 4.8): ``argmin_k |F* - F[k]| + W [k != k_prev]``; ``w_n`` = W [N] >= 0.

    ``k_prev`` < 0 means no previous level (W is then irrelevant). Ties: previous level, then
    the lower index.
    """
    n = forces.shape[0]
    best = -1
    best_cost = np.inf
    if 0 <= k_prev < n:
        best, best_cost = k_prev, abs(f_ref - forces[k_prev])
    for k in range(n):
        if k == k_prev:
            continue
        cost = abs(f_ref - forces[k]) + w_n
        if cost < best_cost:
            best, best_cost = k, cost
    return best


@numba.njit(cache=True)
def fsa2(f_ref: float, forces: np.ndarray, k_prev: int, band_n: float, e_sh: np.ndarray) -> int:
    """FSA2 (Eq. 4.18–4.19, Fig. 4.6) with force band ``band_n`` = F_b [N] >= 0.

    ``e_sh[k]`` = E_sh(k_prev → k) [J] (``switching_energies``); ``k_prev`` must be a valid level.
    """
    n = forces.shape[0]
    k_near = nearest_level(f_ref, forces, -1)
    # k-: least switching energy among the levels in the band below F*, and the nearest level
    k_minus = k_near
    for k in range(n):
        f = forces[k]
        if f_ref - band_n < f < f_ref and k != k_near:
            if e_sh[k] < e_sh[k_minus] or (
                e_sh[k] == e_sh[k_minus]
                and (
                    abs(f_ref - f) < abs(f_ref - forces[k_minus])
                    or (abs(f_ref - f) == abs(f_ref - forces[k_minus]) and k < k_minus)
                )
            ):
                k_minus = k
    # k+: least switching energy among the levels in the band above F* (previous level if none)
    k_plus = -1
    for k in range(n):
        f = forces[k]
        if f_ref < f < f_ref + band_n:
            if (
                k_plus < 0
                or e_sh[k] < e_sh[k_plus]
                or (
                    e_sh[k] == e_sh[k_plus]
                    and (
                        abs(f_ref - f) < abs(f_ref - forces[k_plus])
                        or (abs(f_ref - f) == abs(f_ref - forces[k_plus]) and k < k_plus)
                    )
                )
            ):
                k_plus = k
    if k_plus < 0:
        k_plus = k_prev
    # the smallest force error among (k_prev, k-, k+), in this order of preference on ties
    best, best_err = k_prev, abs(f_ref - forces[k_prev])
    err = abs(f_ref - forces[k_minus])
    if err < best_err:
        best, best_err = k_minus, err
    err = abs(f_ref - forces[k_plus])
    if err < best_err:
        best, best_err = k_plus, err
    return best


def hydraulic_arrays(hp: HydraulicParams) -> tuple[np.ndarray, np.ndarray, float]:
    """(H packed constants, rail pressures [Pa], β0 [Pa]) of a hydraulic configuration."""
    return hp.to_array(), np.ascontiguousarray(hp.rails_pa, dtype=np.float64), float(hp.bulk_modulus_bar * 1e5)


class ModelArrays(NamedTuple):
    """The nominal model of an environment description as the controllers' compiled steps take
    it, in their argument order (``step(obs, ix, params, *model, ...)``)."""

    L: np.ndarray  # leg parameters (LegParams.to_array)
    T: np.ndarray  # transmission parameters
    H: np.ndarray  # hydraulic parameters
    forces: np.ndarray  # (n_levels,) force of each level [N]
    commands: np.ndarray  # (n_levels, 4) int64 rail index per chamber of each level
    rails: np.ndarray  # rail pressures [Pa]
    beta0: float  # fluid bulk modulus at the reference pressure [Pa]
    n_rails: int
    level_of_code: np.ndarray  # level index of each command code


def model_arrays(d: EnvDescription) -> ModelArrays:
    """The nominal model of an environment description (:class:`ModelArrays`)."""
    H, rails, beta0 = hydraulic_arrays(d.hydraulics)
    forces = np.ascontiguousarray(d.force_levels.forces_n, dtype=np.float64)
    commands = np.ascontiguousarray(d.force_levels.commands, dtype=np.int64)
    n_rails = int(d.n_rails)
    return ModelArrays(
        d.leg.to_array(),
        d.transmission.to_array(d.hydraulics.stroke_ab_m),
        H,
        forces,
        commands,
        rails,
        beta0,
        n_rails,
        level_code_table(commands, n_rails),
    )
