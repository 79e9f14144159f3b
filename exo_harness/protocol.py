"""The evaluation protocol of the knee-exoskeleton benchmark (docs/PROTOCOL.md).

Walkers are split by participant into ``train``, ``validation`` and ``test`` (each shipped
cycle's sidecar names its split; :mod:`exo_env.gait.library`). Tuning, hyperparameter search,
checkpoint selection and shipping decisions use the train and validation walkers only, and
seeds outside :data:`EVALUATION_SEEDS`. The headline tables (``exo leaderboard``) run every
controller on the test walkers × :data:`SCENARIOS` × :data:`EVALUATION_SEEDS`.

Each registered controller carries its ``provenance`` (``exo_harness.registry.ControllerEntry``):
what it was tuned and selected on. :func:`violations` checks a provenance record against the
protocol; ``tests/test_protocol.py`` runs it on every shipped controller and policy.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

PROTOCOL_VERSION = "exo-protocol/1"
#: The block of evaluation seeds of the headline tables: no tuning may use them.
EVALUATION_SEEDS: tuple[int, ...] = tuple(range(1000, 1020))
#: The scenarios of the headline tables (``exo_harness.knee_exo.SCENARIOS``).
SCENARIOS: tuple[str, ...] = ("nominal", "no-torque-sensor", "large-noise", "model-mismatch", "realistic-sensors")
TEST_SPLIT = "test"
TUNING_SPLITS = ("train", "validation")
#: The switch budgets of the best-found sequences computed per test walker (the Pareto front's line).
BEST_FOUND_BUDGETS: tuple[int, ...] = (12, 16, 20, 24)


@dataclasses.dataclass(frozen=True)
class Protocol:
    """One run of the protocol: the walkers, seeds and scenarios, and the best-found budgets."""

    walkers: tuple[str, ...]
    seeds: tuple[int, ...]
    scenarios: tuple[str, ...]
    budgets: tuple[int, ...]
    quick: bool = False
    version: str = PROTOCOL_VERSION

    def as_dict(self) -> dict[str, Any]:
        return {
            "version": self.version,
            "walkers": list(self.walkers),
            "seeds": list(self.seeds),
            "scenarios": list(self.scenarios),
            "best_found_budgets": list(self.budgets),
            "quick": self.quick,
        }


def test_walkers() -> list[str]:
    """The shipped cycles of the test split."""
    from exo_env.gait.library import gaits_in_split

    return gaits_in_split(TEST_SPLIT)


def protocol(quick: bool = False) -> Protocol:
    """The full protocol, or its ``quick`` variant (the demo's): every test walker, the first
    evaluation seed, the nominal and realistic-sensors scenarios, two switch budgets. A quick
    table is a preview, not the headline."""
    if quick:
        return Protocol(tuple(test_walkers()), EVALUATION_SEEDS[:1], ("nominal", "realistic-sensors"), (12, 20), True)
    return Protocol(tuple(test_walkers()), EVALUATION_SEEDS, SCENARIOS, BEST_FOUND_BUDGETS)


# ------------------------------------------------------------------------------ provenance
def seeds_of(ranges: Iterable[Any] | None) -> set[int]:
    """The seeds of a provenance record's ``seeds``: ``[[lo, hi], ...]`` inclusive ranges or single seeds."""
    out: set[int] = set()
    for item in ranges or ():
        if isinstance(item, Sequence) and not isinstance(item, str) and len(item) == 2:
            lo, hi = int(item[0]), int(item[1])
            if hi < lo:
                raise ValueError(f"provenance: seed range {list(item)} ends before it starts")
            out.update(range(lo, hi + 1))
        elif isinstance(item, int) and not isinstance(item, bool):
            out.add(item)
        else:
            raise ValueError(f"provenance: seeds must be [lo, hi] ranges or integers, got {item!r}")
    return out


def subjects_of(gaits: Iterable[str]) -> dict[str, str]:
    """Gait name → its participant (the sidecar's ``subject``), for the shipped cycles among ``gaits``."""
    from exo_env.gait.library import library_entries

    by_name = {e.name: e.subject for e in library_entries()}
    return {g: by_name[g] for g in gaits if g in by_name}


def set_violations(provenance: Mapping[str, Any], name: str = "controller") -> list[str]:
    """The tuning and selection sets of ``provenance`` that break the protocol: one holding a
    test walker (or another cycle of a test participant), an evaluation seed, or a gait that is
    not a shipped cycle (it cannot be checked). Empty when they comply."""
    from exo_env.gait.library import library_entries

    test = {e.name: e.subject for e in library_entries() if e.split == TEST_SPLIT}
    test_subjects = set(test.values())
    out = []
    for stage in ("tuned_on", "selected_on"):
        rec = provenance.get(stage)
        if rec is None:
            continue
        if not isinstance(rec, Mapping):
            out.append(f"{name}: provenance {stage!r} must be a mapping of gaits and seeds, got {rec!r}")
            continue
        gaits = list(rec.get("gaits") or [])
        known = subjects_of(gaits)
        for g, subject in known.items():
            if g in test or subject in test_subjects:
                out.append(f"{name}: {stage} holds {g!r} (participant {subject}, in the test split)")
        unknown = [g for g in gaits if g not in known]
        if unknown:
            out.append(f"{name}: {stage} names gaits that are not shipped cycles: {unknown}")
        hit = sorted(seeds_of(rec.get("seeds")) & set(EVALUATION_SEEDS))
        if hit:
            out.append(f"{name}: {stage} uses evaluation seeds {hit[0]}-{hit[-1]} ({len(hit)} of them)")
    return out


def violations(provenance: Mapping[str, Any] | None, name: str = "controller") -> list[str]:
    """Everything in ``provenance`` that keeps a controller from complying with the protocol: a
    missing record, :func:`set_violations`, and a record that says the test walkers were looked
    at during its development (``test_walkers_seen``). Empty when it complies."""
    if provenance is None:
        return [f"{name}: no provenance recorded (what it was tuned and selected on)"]
    out = []
    if provenance.get("test_walkers_seen"):
        seen = provenance["test_walkers_seen"]
        out.append(f"{name}: the test walkers were looked at during its development ({seen})")
    return out + set_violations(provenance, name)
