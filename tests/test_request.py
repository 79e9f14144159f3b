"""The comparison's request (exo_harness.request.CompareRequest): every option checked once, at
build time, each error naming its option; the request frozen; exo compare builds it once and the
runners consume it without checking any option again."""

from __future__ import annotations

import dataclasses
import json

import pytest

from exo_harness import compare as C
from exo_harness import request as Q
from exo_harness.cli import main


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"env": "med-swing", "rails": 3}, "--rails: knee-exo option(s), not for --env med-swing"),
        ({"env": "med-swing", "gaits": ["all"], "n_cycles": 2}, "--gaits, --cycles: knee-exo option(s)"),
        ({"controllers": ["pd-fsa2", "pd-fsa2"]}, "names a controller twice"),
        ({"controllers": ["pd-fsa2"], "controller_params": {"pd-fsa1": {}}}, "not among those run"),
        ({"controllers": ["pd-fsa2"], "controller_params": {"pd-fsa2": {"nope": 1}}}, "has no parameter 'nope'"),
        ({"scenarios": ["nominal", "windy"]}, "unknown scenario 'windy'"),
        ({"seeds": 0}, "seeds must be >= 1"),
        ({"rails": 9}, "--rails: pressure_rails must be an integer in [2, 6], got 9"),
        ({"gaits": ["all"], "rails": 3}, "--rails is for a comparison on one gait"),
        ({"gaits": ["all"], "gait": "sm2019_2014004_c4"}, "--gaits replaces --gait"),
        ({"gait_figures": True}, "--gait-figures is for a comparison on several gaits"),
        ({"contact": ["a", "b"]}, "--contact takes one model per gait"),
        ({"gaits": ["test"], "contact": ["a"]}, "--contact: give one contact model per gait (4), got 1"),
    ],
)
def test_every_option_is_checked_at_build_time_and_named(tmp_path, kwargs, message):
    with pytest.raises(ValueError) as err:
        Q.CompareRequest.build(tmp_path / "out", **kwargs)
    assert message in str(err.value)
    assert not (tmp_path / "out").exists()


def test_the_request_is_frozen_and_resolves_defaults_sets_and_overrides(tmp_path):
    r = Q.CompareRequest.build(tmp_path / "o", ["pd-fsa2"], ["nominal"], seeds=2, rails=3, contact="opensim_subject01")
    assert r.seeds == (0, 1) and r.gait == "opensim_subject01" and not r.several_gaits
    assert dict(r.env_overrides) == {"contact": "opensim_subject01", "pressure_rails": 3}
    assert r.n_runs == 2
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.seeds = (5,)  # type: ignore[misc]
    several = Q.CompareRequest.build(tmp_path / "g", ["pd-fsa2"], ["nominal"], seeds=1, gaits=["test"])
    assert several.several_gaits and len(several.gaits) == 4 and len(several.contacts) == 4
    assert several.n_runs == 4
    pair = ["sm2019_2014004_c4", "sm2019_2014004_c5"]
    own = Q.CompareRequest.build(tmp_path / "g2", ["pd-fsa2"], ["nominal"], gaits=pair, contact=["a", "b"])
    assert own.contacts == ("a", "b") and own.contact is None and own.env_overrides == {}
    one = Q.CompareRequest.build(tmp_path / "g1", ["pd-fsa2"], ["nominal"], gaits=["sm2019_2014004_c4"])
    assert not one.several_gaits and one.gait == "sm2019_2014004_c4"
    med = Q.CompareRequest.build(tmp_path / "m", ["zero"], ["reference-sweep"], seeds=1, env="med-swing")
    assert med.points == 9 and med.n_runs == 9


def test_exo_compare_builds_one_request_and_the_runner_checks_nothing_again(tmp_path, monkeypatch):
    built: list[Q.CompareRequest] = []
    real_build = Q.CompareRequest.build.__func__

    def build(cls, *args, **kwargs):
        r = real_build(cls, *args, **kwargs)
        built.append(r)
        # from here on no check may run: the runner consumes the request as it is
        for name in ("check_controller_params", "resolve_selection", "expand_gaits", "gait_contacts"):
            monkeypatch.setattr(Q, name, _forbidden(name))
        return r

    monkeypatch.setattr(Q.CompareRequest, "build", classmethod(build))
    ran: list[Q.CompareRequest] = []
    real_execute = C.execute
    monkeypatch.setattr(C, "execute", lambda r, progress=None: ran.append(r) or real_execute(r, progress))
    out = tmp_path / "c"
    argv = ["compare", "--controllers", "pd-fsa2", "--scenarios", "nominal", "--seeds", "1", "--jobs", "1"]
    assert main(argv + ["--param", "pd-fsa2.kp=2.0", "--no-figures", "--out", str(out)]) == 0
    assert len(built) == 1 and ran == built
    doc = json.loads((out / "aggregate.json").read_text())
    assert doc["settings"]["controller_params"] == {"pd-fsa2": {"kp": 2.0}}


def _forbidden(name: str):
    def fail(*_args, **_kwargs):
        raise AssertionError(f"{name} ran after the request was built")

    return fail
