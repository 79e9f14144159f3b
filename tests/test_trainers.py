"""The trainer registry (exo_harness.trainers) and `exo train`'s dispatch through it."""

from __future__ import annotations

from pathlib import Path

import pytest

from exo_harness import cli
from exo_harness import trainers as T


@pytest.fixture
def table(monkeypatch):
    """The registry's table with one made-up trainer beside the project's, restored after."""
    calls: list[tuple] = []

    def fake_run(config, out, *, resume, quiet, flavour):
        calls.append((config, out, resume, quiet, flavour))
        return Path(out)

    entries = dict(T.trainers())
    entries["fake"] = T.TrainerEntry(
        "fake", fake_run, "med-swing", "configs/fake.yaml", "a made-up trainer", resumable=True, params={"flavour": 3}
    )
    monkeypatch.setattr(T, "_table", entries)
    return calls


def test_the_project_registers_its_trainers_with_their_configurations():
    found = T.trainers()
    assert {"ppo", "med-sac", "med-ppo"} <= set(found)
    root = Path(__file__).resolve().parents[1]
    for entry in found.values():
        if entry.name in ("ppo", "med-sac", "med-ppo"):
            assert (root / entry.default_config).is_file(), entry.default_config
            assert callable(entry.load())  # the function is there (imported only now)
    assert found["ppo"].env == "knee-exo" and found["ppo"].resumable
    assert found["med-sac"].params == {"algorithm": "sac"} and not found["med-sac"].resumable


def test_run_passes_the_default_configuration_the_flags_and_the_fixed_params(table):
    assert T.run("fake", None, "out", quiet=True) == Path("out")
    T.run("fake", "mine.yaml", "out2", resume=True)
    assert table == [("configs/fake.yaml", "out", False, True, 3), ("mine.yaml", "out2", True, False, 3)]


def test_exo_train_dispatches_through_the_registry(table):
    assert cli.main(["train", "fake", "--out", "o", "--quiet"]) == 0
    assert table == [("configs/fake.yaml", "o", False, True, 3)]


def test_unknown_trainers_resume_and_bad_entries_are_refused_by_name(table, monkeypatch):
    with pytest.raises(ValueError, match="unknown trainer 'nope'.*fake"):
        T.run("nope", None, "o")
    with pytest.raises(ValueError, match="'med-sac' cannot resume"):
        T.run("med-sac", None, "o", resume=True)
    with pytest.raises(SystemExit, match="exo train med-sac: .*cannot resume"):
        cli.main(["train", "med-sac", "--out", "o", "--resume"])
    with pytest.raises(ValueError, match="env must be one of"):
        T.TrainerEntry("x", "m:f", "no-such-env", "c.yaml")
    with pytest.raises(ValueError, match="without spaces"):
        T.TrainerEntry("x y", "m:f", "knee-exo", "c.yaml")
    with pytest.raises(ValueError, match="'module:attribute'"):
        T.TrainerEntry("x", "no_colon", "knee-exo", "c.yaml")

    def twice():
        return [{"name": "ppo", "entry_point": "m:f", "env": "knee-exo", "default_config": "c.yaml"}]

    monkeypatch.setattr(T, "_table", None)
    monkeypatch.setattr(T, "providers", lambda *a: [("mine", twice), ("theirs", twice)])
    with pytest.raises(ValueError, match="'ppo' registered twice: by mine and theirs"):
        T.trainers()


def test_a_medswing_configuration_for_the_other_algorithm_is_refused_before_training(tmp_path):
    from agents.med_rl import run

    root = Path(__file__).resolve().parents[1]
    with pytest.raises(ValueError, match=r"med_ppo\.yaml: algorithm is ppo, not sac"):
        run(root / "configs" / "med_ppo.yaml", tmp_path / "o", algorithm="sac")
    assert not (tmp_path / "o").exists()
