"""The assembled plant: parameter groups + gait table, packed for the compiled kernel."""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping

import numpy as np

from exo_env.checks import real_in
from exo_env.plant import kernel as K
from exo_env.plant.contact import ContactParams
from exo_env.plant.hydraulics import (
    ForceLevels,
    HydraulicParams,
    chamber_volumes,
    fluid_state,
    force_levels,
    level_code_table,
)
from exo_env.plant.leg import LegParams
from exo_env.plant.trajectory import GaitTable
from exo_env.plant.transmission import TransmissionParams

GRF_MODES = {"model": K.GRF_MODEL, "data": K.GRF_DATA, "none": K.GRF_NONE}


@dataclasses.dataclass(frozen=True)
class IntegratorSettings:
    """Step lengths of the fixed-step multi-rate integrator (``kernel.plant_step_into``), in s.

    Defaults are chosen against the stiff reference solver (``reference.py``): over the
    embedded gait cycle they keep the knee angle within ~0.03° RMS and the supply energy within
    ~1 % of it (``tests/test_integrator.py``, ``docs/MODEL.md``), at a cost the benchmarks
    require (``docs/BENCHMARKS.md``).
    """

    mech_step_s: float = 2.0e-3  # mechanics (Heun steps)
    chamber_step_s: float = 1.0e-3  # chamber pressures while their valves rest
    valve_step_s: float = 2.5e-4  # chamber pressures while their valves open or close
    settle_step_s: float = 3.4e-4  # chamber pressures during the settling window after
    settle_window_s: float = 2.0e-3  # length of that window (rounded up to mechanical steps)

    def __post_init__(self) -> None:
        # the mechanical step first: the pressure steps are bounded by it, so a bad one must be
        # blamed on itself rather than on a pressure step
        mech = real_in("integrator: 'mech_step_s'", self.mech_step_s, 1e-6, 0.1, unit="s")
        object.__setattr__(self, "mech_step_s", mech)
        for name in ("chamber_step_s", "valve_step_s", "settle_step_s"):
            v = real_in(f"integrator: '{name}'", getattr(self, name), 1e-7, mech, unit="s (at most mech_step_s)")
            object.__setattr__(self, name, v)
        window = real_in("integrator: 'settle_window_s'", self.settle_window_s, 0.0, 0.1, unit="s")
        object.__setattr__(self, "settle_window_s", window)

    @classmethod
    def parse(cls, spec: IntegratorSettings | Mapping[str, float] | None) -> IntegratorSettings:
        if spec is None or isinstance(spec, cls):
            return spec or cls()
        if not isinstance(spec, Mapping):
            raise ValueError(f"integrator: expected a mapping of step lengths or IntegratorSettings, got {spec!r}")
        valid = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(spec) - valid)
        if unknown:
            raise ValueError(f"integrator: unknown key(s) {unknown}; valid keys: {sorted(valid)}")
        return cls(**dict(spec))

    def to_array(self, dt: float) -> np.ndarray:
        """The kernel's settings array (``kernel.I_*``) for control period ``dt``."""
        n_mech = max(1, int(math.ceil(dt / self.mech_step_s - 1e-9)))
        h = dt / n_mech

        def per_step(step: float) -> int:
            return max(1, int(math.ceil(h / step - 1e-9)))

        I = np.zeros(K.I_SIZE)
        I[K.I_DT], I[K.I_NMECH] = dt, n_mech
        I[K.I_SETTLE] = math.ceil(self.settle_window_s / h - 1e-9)  # in mechanical steps
        I[K.I_NFINE], I[K.I_NSETTLE] = per_step(self.valve_step_s), per_step(self.settle_step_s)
        I[K.I_NCOARSE] = per_step(self.chamber_step_s)
        return I


def force_classes(forces_n: np.ndarray, rel_tol: float = 1e-9) -> np.ndarray:
    """Class index of each force in the sorted ``forces_n`` [N]: forces equal to within
    ``rel_tol`` of the largest |force| (rounding of Σ ± p A) share a class; classes count up."""
    forces = np.asarray(forces_n, dtype=float)
    tol = rel_tol * max(1.0, float(np.max(np.abs(forces))))
    return np.concatenate([[0], np.cumsum(np.diff(forces) > tol)]).astype(np.int64)


@functools.lru_cache(maxsize=64)  # e.g. a dead-volume spread makes new hydraulics each episode
def _command_tables(hydraulics: HydraulicParams) -> tuple[ForceLevels, np.ndarray, np.ndarray, np.ndarray]:
    """The force levels, the level of every command code, the force class of every level and
    the compiled step's code table of ``hydraulics`` (a frozen, hashable parameter group); made
    once per parameter set (a randomised reset rebuilds the plant, mostly with the same
    hydraulics). Shared, not to be modified."""
    levels = force_levels(hydraulics)
    # level index of every valve command, by mixed-radix code (chamber A least significant)
    level_of_code = level_code_table(levels.commands, hydraulics.n_rails)
    # levels of equal steady-state force form one force class: with more than two rails
    # several commands give the same force (3 rails, default areas: 81 commands, 49 forces),
    # and changing between them is not a force switch
    force_class_of_level = force_classes(levels.forces_n)
    # per command code: row 0 its level, row 1 its force class (the compiled step's table)
    code_table = np.stack([level_of_code, force_class_of_level[level_of_code]])
    return levels, level_of_code, force_class_of_level, code_table


class Plant:
    """One exoskeleton–leg plant on one gait table, stepped at the control period ``dt``.

    The state lives in arrays the caller owns (``new_state``), so the same plant description
    serves one environment or many.
    """

    def __init__(
        self,
        gait: GaitTable,
        hydraulics: HydraulicParams,
        transmission: TransmissionParams,
        leg: LegParams,
        contact: ContactParams | None,
        grf: str = "model",
        dt: float = 0.01,
        integrator: IntegratorSettings | Mapping[str, float] | None = None,
    ) -> None:
        if grf not in GRF_MODES:
            raise ValueError(f"grf must be one of {sorted(GRF_MODES)}, got {grf!r}")
        if grf == "model" and contact is None:
            raise ValueError("grf='model' needs contact parameters")
        dt = real_in("dt", dt, 1e-4, 0.1, unit="s")
        self.gait = gait
        self.hydraulics = hydraulics
        self.transmission = transmission
        self.leg = leg
        self.contact = contact if contact is not None else ContactParams()
        self.grf = grf
        self.grf_mode = GRF_MODES[grf]
        self.dt = float(dt)
        self.integrator = IntegratorSettings.parse(integrator)
        self.I = self.integrator.to_array(self.dt)
        self.H = hydraulics.to_array()
        self.rails = hydraulics.rails_pa
        self.T = transmission.to_array(hydraulics.stroke_ab_m)
        self.L = leg.to_array()
        self.C = self.contact.to_array()
        self.levels: ForceLevels
        self.levels, self.level_of_code, self.force_class_of_level, self.code_table = _command_tables(hydraulics)
        self.n_force_classes = int(self.force_class_of_level[-1]) + 1
        self.n_rails = hydraulics.n_rails
        # commands older than the dead time are never needed
        self.n_hist = int(math.ceil(hydraulics.valve_dead_time_s / self.dt + 1e-12)) + 1

    def new_state(self, t0: float, command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State at time ``t0`` on the reference motion, valves settled at ``command``."""
        command = np.asarray(command, dtype=np.int64)
        S = np.zeros(K.state_size(self.n_rails))
        row = self.gait.sample(t0)[0]
        S[K.S_T] = t0
        S[K.S_PHI2] = row[K.G_PHI2]
        S[K.S_DPHI2] = row[K.G_DPHI2]
        S[K.S_P : K.S_P + 4] = self.rails[command]
        for i, p in enumerate(self.rails[command]):
            S[K.S_LV + i], S[K.S_IB + i] = fluid_state(p, self.H)
        y = np.zeros((4, self.n_rails))
        y[np.arange(4), command] = 1.0
        S[K.S_Y :] = y.ravel()
        S[K.S_MEM : K.S_MEM + 4] = np.nan
        S[K.S_DDPHI2] = row[K.G_DDPHI2]
        if self.grf_mode == K.GRF_MODEL:
            K.warm_contact_memory(S, self.gait.table, self.gait.period_s, self.gait.belt_speed_m_s, self.L, self.C, 400)
        hist = np.tile(command, (self.n_hist, 1))
        return S, hist

    def step(self, S: np.ndarray, hist: np.ndarray, command: np.ndarray, out: np.ndarray) -> None:
        """Advance ``S`` by one control period under ``command`` (int64, 4 rail indices)."""
        scratch = np.empty(K.step_scratch_size(self.rails.shape[0], self.gait.table.shape[1]))
        K.plant_step_into(
            S,
            hist,
            command,
            self.I,
            self.gait.table,
            self.gait.period_s,
            self.gait.belt_speed_m_s,
            self.H,
            self.rails,
            self.T,
            self.L,
            self.C,
            self.grf_mode,
            out,
            scratch,
        )

    def outputs(self, S: np.ndarray, out: np.ndarray) -> None:
        """Evaluate the outputs (``kernel.O_*``) at state ``S`` without advancing it."""
        K.plant_outputs_into(
            S,
            self.gait.table,
            self.gait.period_s,
            self.gait.belt_speed_m_s,
            self.H,
            self.T,
            self.L,
            self.C,
            self.grf_mode,
            out,
            np.empty(self.gait.table.shape[1]),  # the kernel's work row
        )

    def volumes(self, z1: float) -> np.ndarray:
        """Chamber volumes V_A..V_D [m³] at piston position z1 [m]."""
        v = np.empty(4)
        chamber_volumes(z1, self.H, v)
        return v
