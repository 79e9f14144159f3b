"""Every shipped controller and policy records what it was tuned and selected on, and no tuning
or selection set of any of them holds a test walker, a test participant's other cycles or an
evaluation seed (docs/PROTOCOL.md). The headline table is only citable if this holds."""

from __future__ import annotations

import pytest

from exo_harness import protocol as P
from exo_harness import registry as R

SHIPPED = [e.name for e in R.entries("knee-exo")]


def test_the_project_ships_its_controllers_with_the_registry():
    assert {"pd-fsa1", "pd-fsa2", "mpc-brute", "mpc-de", "mpc-long", "ppo", "ppo-gaits"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_no_shipped_controller_was_tuned_or_selected_on_test_walkers_or_evaluation_seeds(name):
    entry = R.entry("knee-exo", name)
    assert entry.provenance is not None, f"{name}: no provenance recorded"
    assert entry.family, f"{name}: no family recorded"
    assert P.set_violations(entry.provenance, name) == []
    for stage in ("tuned_on", "selected_on"):
        rec = entry.provenance.get(stage)
        if rec is not None:  # every set names what it used: gaits of the library, seed ranges
            assert set(rec) <= {"gaits", "seeds", "note"}
            P.seeds_of(rec.get("seeds"))


def test_the_evaluation_seeds_and_the_test_split_are_disjoint_from_the_tuning_splits():
    from exo_env.gait.library import library_entries

    entries = library_entries()
    test = {e.subject for e in entries if e.split == P.TEST_SPLIT}
    tuning = {e.subject for e in entries if e.split in P.TUNING_SPLITS}
    assert test and tuning and not test & tuning
    assert len(P.EVALUATION_SEEDS) == 20 and min(P.EVALUATION_SEEDS) >= 1000
