"""The ``model-mismatch`` scenario: the simulated plant is perturbed per seed within the stated
ranges, deterministically, while the description a controller receives stays nominal."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from exo_env.env import KneeExoEnv
from exo_env.randomization import CONTACT_DAMPINGS, CONTACT_STIFFNESSES
from exo_harness.harness import RunSpec, get_scenario, run_one
from exo_harness.knee_exo import MISMATCH_SPREADS

SPREADS = dict(MISMATCH_SPREADS)


def _mismatch_env() -> KneeExoEnv:
    return KneeExoEnv(**get_scenario("model-mismatch").env_kwargs())


def _plant_values(env: KneeExoEnv) -> dict[str, float]:
    p = env.plant
    values = {
        "shank_mass_kg": p.leg.shank_mass_kg,
        "foot_inertia_kg_m2": p.leg.foot_inertia_kg_m2,
        "knee_friction_nms": p.leg.knee_friction_nms,
        "dead_volume_m3": p.hydraulics.dead_volume_m3,
        "valve_dead_time_s": p.hydraulics.valve_dead_time_s,
        "valve_ramp_time_s": p.hydraulics.valve_ramp_time_s,
    }
    values.update({n: getattr(p.contact, n) for n in CONTACT_STIFFNESSES + CONTACT_DAMPINGS})
    return values


def test_perturbation_is_deterministic_per_seed_and_differs_across_seeds():
    a, b = _mismatch_env(), _mismatch_env()
    a.reset(seed=4)
    b.reset(seed=4)
    assert _plant_values(a) == _plant_values(b)
    seen = []
    for seed in range(4):
        a.reset(seed=seed)
        seen.append(_plant_values(a))
    # a constant of each contact group that the nominal (fitted) model has non-zero: a fitted zero
    # stays zero under the perturbation
    nominal = _plant_values(KneeExoEnv())
    stiffness = next(n for n in CONTACT_STIFFNESSES if nominal[n] != 0)
    damping = next(n for n in CONTACT_DAMPINGS if nominal[n] != 0)
    for key in ("shank_mass_kg", "knee_friction_nms", "dead_volume_m3", "valve_dead_time_s", stiffness, damping):
        assert len({v[key] for v in seen}) == 4, key  # every group varies from seed to seed
    a.reset(seed=4)
    assert _plant_values(a) == _plant_values(b)  # and comes back with its seed


def test_perturbations_lie_within_their_ranges_and_move_together():
    nominal = KneeExoEnv()
    ref = _plant_values(nominal)
    env = _mismatch_env()
    for seed in range(10):
        env.reset(seed=seed)
        v = _plant_values(env)
        ratio = {k: v[k] / ref[k] for k in ref if ref[k] != 0}
        groups = {
            "mass_spread": ("shank_mass_kg", "foot_inertia_kg_m2"),
            "friction_spread": ("knee_friction_nms",),
            "dead_volume_spread": ("dead_volume_m3",),
            "valve_timing_spread": ("valve_dead_time_s", "valve_ramp_time_s"),
            "contact_stiffness_spread": tuple(n for n in CONTACT_STIFFNESSES if ref[n] != 0),
            "contact_damping_spread": tuple(n for n in CONTACT_DAMPINGS if ref[n] != 0),
        }
        for spread, names in groups.items():
            factors = [ratio[n] for n in names]
            assert all(1 - SPREADS[spread] <= f <= 1 + SPREADS[spread] for f in factors), (spread, factors)
            np.testing.assert_allclose(factors, factors[0], rtol=1e-12)  # one factor per group
        # a fitted stiffness or damping of zero stays zero
        assert all(v[n] == 0 for n in CONTACT_STIFFNESSES + CONTACT_DAMPINGS if ref[n] == 0)


def _description_fields(env: KneeExoEnv) -> dict:
    d = env.describe()
    out = {f.name: getattr(d, f.name) for f in dataclasses.fields(d) if f.name != "force_levels"}
    out["forces_n"] = d.force_levels.forces_n.tolist()
    out["commands"] = d.force_levels.commands.tolist()
    gait = out.pop("gait")  # compared by value (a GaitCycle compares by identity)
    out["gait"] = (gait.name, gait.t.tolist(), gait.hip.tolist(), gait.knee.tolist(), gait.ankle.tolist())
    return out


def test_the_description_stays_nominal():
    nominal = KneeExoEnv()
    nominal.reset(seed=0)
    env = _mismatch_env()
    for seed in (0, 1):
        env.reset(seed=seed)
        assert env.plant.leg != nominal.plant.leg and env.plant.hydraulics != nominal.plant.hydraulics
        assert _description_fields(env) == _description_fields(nominal)
        assert env.contact == nominal.contact  # the configured contact model, not the perturbed one


def test_a_mismatch_run_is_reproducible():
    spec = RunSpec("pd-fsa2", get_scenario("model-mismatch"), seed=3, keep_trace=False)
    first, second = run_one(spec).record, run_one(spec).record
    assert first["metrics"]["e_pos_rms_deg"] == second["metrics"]["e_pos_rms_deg"]
    assert first["config"]["env"]["randomize"] == dict(MISMATCH_SPREADS)
    nominal = run_one(dataclasses.replace(spec, scenario=get_scenario("nominal"))).record
    assert nominal["metrics"]["e_pos_rms_deg"] != pytest.approx(first["metrics"]["e_pos_rms_deg"], rel=1e-6)
