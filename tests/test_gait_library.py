"""The shipped gait library: every cycle valid with its own leg and contact model, the split by
subject, and ``exo gait list``."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from exo_env.gait import library, list_shipped_gaits, load_gait
from exo_env.gait.cycle import GAIT_DIR, GaitDataError
from exo_harness.cli import main as exo_main


def test_library_size_and_split_by_subject():
    entries = library.library_entries()
    assert len(entries) >= 9
    library.check_split(entries)  # no subject in both splits
    subjects = {e.subject for e in entries}
    assert len(subjects) >= 6
    assert {e.sex for e in entries} >= {"M", "F"}
    for split in library.SPLITS:
        names = library.gaits_in_split(split)
        assert names and all(load_gait(n).meta["split"] == split for n in names)
    assert sorted(sum((library.gaits_in_split(s) for s in library.SPLITS), [])) == list_shipped_gaits()
    by_split = {split: {e.subject for e in entries if e.split == split} for split in library.SPLITS}
    assert all(by_split.values())  # a train, a validation and a test participant at least
    assert not (by_split["test"] & by_split["train"] or by_split["validation"] & (by_split["train"] | by_split["test"]))


def test_library_spans_slow_self_selected_and_fast_walking():
    entries = library.library_entries()
    slow = [e for e in entries if e.condition.startswith("C1")]  # the dataset's 0-0.4 m/s condition
    assert len(slow) >= 2 and max(e.speed_m_s for e in slow) < 0.5
    assert all(e.speed_m_s > 0.7 for e in entries if not e.condition.startswith("C1"))  # self-selected, fast
    assert max(e.speed_m_s for e in entries) >= 1.6
    # a very slow stride is long: the cycle period grows as the speed falls
    assert min(load_gait(e.name).period_s for e in slow) > 2.0


@pytest.mark.parametrize("name", list_shipped_gaits())
def test_shipped_cycle_checks_and_names_its_files(name):
    assert exo_main(["gait", "check", str(GAIT_DIR / f"{name}.csv")]) == 0
    meta = load_gait(name).meta
    for key in ("source", "license"):
        assert json.loads((GAIT_DIR / f"{name}.json").read_text())[key].strip()
    if name.startswith("sm2019_"):
        assert "CC BY 4.0" in load_gait(name).license and "10.1038/s41597-019-0124-4" in meta["citation"]
        assert (GAIT_DIR / meta["leg_params"]).is_file() and (GAIT_DIR / meta["contact_params"]).is_file()
        assert set(meta["contact_fit"]) >= {"e_mgrf_rms_nm", "e_fy_percent", "e_fx_percent", "e_impulse_percent"}


def test_gait_list_prints_the_split(capsys):
    assert exo_main(["gait", "list"]) == 0
    out = capsys.readouterr().out
    for name in list_shipped_gaits():
        assert name in out
    assert "| train |" in out and "| test |" in out


def test_a_subject_in_both_splits_is_refused():
    e = library.library_entries()[0]
    clash = [
        e,
        library.LibraryEntry(**{**e.__dict__, "name": "other", "split": "test" if e.split == "train" else "train"}),
    ]
    with pytest.raises(GaitDataError, match="both"):
        library.check_split(clash)
    with pytest.raises(ValueError, match="split"):
        library.gaits_in_split("holdout")


# The reproduction of the Schreiber & Moissenet cycles from their raw c3d trials: the trimmed
# copies shipped in data/schreiber-moissenet-2019/ (its README), or the folder EXO_GAIT_RAW_DIR
# names (e.g. the originals, data/schreiber-moissenet-2019/README.md says where they are).
RAW_DIR_ENV = "EXO_GAIT_RAW_DIR"
# With EXO_GAIT_REFIT=1 as well, the reproduction includes the contact fit (5-20 s a cycle): the
# contact file byte for byte and the whole sidecar, its recorded fit errors included. Without it
# the sidecar's fit entries (contact_params, contact_fit), which a refit of the library rewrites,
# are left out of the comparison.
REFIT_ENV = "EXO_GAIT_REFIT"
# cgb_params: MedSwing's compass-gait fit of the cycle, named by python -m tools.studies.med_walker_cgb
# --write after the import (not the importer's), checked in tests/test_med_identify.py
FIT_KEYS = {"contact_params", "contact_fit", "cgb_params"}


def _sm2019_names() -> list[str]:
    from tools.gait.build_library import commands

    return [c[c.index("--name") + 1] for c in commands("RAW_DIR")]


def test_every_shipped_sm2019_cycle_has_its_raw_trial_shipped():
    from tools.gait.build_library import REPRODUCED_RAW, SHIPPED_RAW_DIR, commands

    shipped = sorted(n for n in list_shipped_gaits() if n.startswith("sm2019_"))
    assert sorted(_sm2019_names()) == shipped  # every shipped cycle has its build command
    trials = {Path(c[c.index("--c3d") + 1]).name for c in commands(str(SHIPPED_RAW_DIR))}
    assert trials == {f"{t}.c3d" for t in REPRODUCED_RAW}
    files = sorted(SHIPPED_RAW_DIR.glob("*.c3d"))
    assert {p.name for p in files} == trials
    assert sum(p.stat().st_size for p in files) < 4_000_000  # trimmed: a few MB at most
    readme = (SHIPPED_RAW_DIR / "README.md").read_text()
    assert "CC BY 4.0" in readme and "10.1038/s41597-019-0124-4" in readme and "10.6084/m9.figshare.7734767" in readme
    assert all(p.name in readme for p in files)


@pytest.mark.parametrize("name", _sm2019_names())  # every Schreiber & Moissenet cycle, by its build command
def test_import_reproduces_shipped_cycles_from_their_raw_files(name, tmp_path):
    pytest.importorskip("ezc3d", reason="reading .c3d needs the c3d extra: pip install 'exo-env[c3d]'")
    from tools.gait.build_library import SHIPPED_RAW_DIR, commands

    raw = os.environ.get(RAW_DIR_ENV) or str(SHIPPED_RAW_DIR)
    (cmd,) = [c for c in commands(raw) if c[c.index("--name") + 1] == name]
    c3d = Path(cmd[cmd.index("--c3d") + 1])
    if not c3d.is_file() and os.environ.get(RAW_DIR_ENV):
        pytest.skip(f"{c3d.name} is not in {RAW_DIR_ENV}={raw}")
    assert c3d.is_file(), f"{c3d}: the shipped raw trial is missing"
    cmd[cmd.index("--out-dir") + 1] = str(tmp_path)
    refit = os.environ.get(REFIT_ENV, "") not in ("", "0")
    assert exo_main(cmd[1:] + ([] if refit else ["--no-fit"])) == 0
    new, shipped = load_gait(tmp_path / f"{name}.csv"), load_gait(name)
    assert (tmp_path / f"{name}.csv").read_text() == (GAIT_DIR / f"{name}.csv").read_text()
    assert (tmp_path / f"{name}_leg.yaml").read_text() == (GAIT_DIR / f"{name}_leg.yaml").read_text()
    if refit:
        suffix = "_contact.yaml"
        assert (tmp_path / f"{name}{suffix}").read_text() == (GAIT_DIR / f"{name}{suffix}").read_text()
        shipped_meta = json.loads((GAIT_DIR / f"{name}.json").read_text())
        shipped_meta.pop("cgb_params", None)  # named after the import (above)
        assert json.loads((tmp_path / f"{name}.json").read_text()) == shipped_meta
    else:
        assert not FIT_KEYS & set(new.meta)  # --no-fit writes none of them
    assert {k: v for k, v in new.meta.items() if k not in FIT_KEYS} == {
        k: v for k, v in shipped.meta.items() if k not in FIT_KEYS
    }
    # the sidecar's other fields in the shipped order, as the import writes them
    written = json.loads((tmp_path / f"{name}.json").read_text())
    shipped_json = json.loads((GAIT_DIR / f"{name}.json").read_text())
    assert list(written) == [k for k in shipped_json if k not in FIT_KEYS]


# Bounds on every shipped cycle's contact fit, exo fit-grf's default quality targets
# (exo_env.plant.contact_fit.FitTargets): e_Fy,rms at most 30 % of the data's rms, e_MGRF,rms at
# most 8 N·m, the vertical impulse per cycle within 5 % of the recorded one.
FY_BOUND_PERCENT, MGRF_BOUND_NM, IMPULSE_BOUND_PERCENT = 30.0, 8.0, 5.0


@pytest.mark.parametrize("name", list_shipped_gaits())
def test_library_contact_fit_meets_the_bounds_and_its_sidecar(name):
    """Every shipped cycle's contact model, loaded from its file and evaluated afresh on the cycle,
    gives exactly the errors its sidecar records (to the recorded digits: e_MGRF,rms to 0.001 N·m,
    F_y, F_x and the vertical impulse to 0.1 % of the data's; ``exo gait list`` prints them); its
    thresholds lie off every sample height of the rigid chain (a rounding of the file cannot move
    a touch-down by a sample). Every cycle is fitted by exo fit-grf with its default options
    (the recorded command): the roll-over structure, e_MGRF,rms <= 8 N·m, F_y error <= 30 % of
    the data's rms, impulse within 5 %, the vertical springs within the heel-pad bound
    (docs/MODEL.md §5.2) and the vertical dampers within theirs (§5.3), no touch-down spike."""
    from exo_env.plant.contact import ContactParams, gait_contact_config
    from exo_env.plant.contact_fit import (
        MAX_DAMPING_Y_NS_M,
        ROLL_OVER_MAX_STIFFNESS_Y_N_M,
        chain_kinematics,
        evaluate_fit,
    )
    from exo_env.plant.leg import resolve_gait_leg

    gait = load_gait(name)
    leg, _ = resolve_gait_leg(gait)
    params = ContactParams.load(gait_contact_config(gait))
    errors = evaluate_fit(gait, leg, params)
    kin = chain_kinematics(gait, leg)
    n = kin.t.size
    grf = np.asarray(gait.grf)
    fy_percent = 100 * errors["e_fy_rms_n"] / float(np.sqrt(np.mean(grf[:, 1] ** 2)))
    fx_percent = 100 * errors["e_fx_rms_n"] / float(np.sqrt(np.mean(grf[:, 0] ** 2)))
    # the impulse per cycle by the trapezoidal rule over the closed cycle, of the model's vertical
    # force in steady state (a cycle run before it for the contact memory)
    model_fy = kin.tiled(2).evaluate(params).force[n:, 1]

    def impulse(fy: np.ndarray) -> float:
        return float(np.trapezoid(np.append(fy, fy[0]), dx=gait.period_s / n))

    impulse_percent = 100 * (impulse(model_fy) - impulse(grf[:, 1])) / impulse(grf[:, 1])
    recorded = gait.meta["contact_fit"]
    evaluated = {
        "e_mgrf_rms_nm": errors["e_mgrf_rms_nm"],
        "e_fy_percent": fy_percent,
        "e_fx_percent": fx_percent,
        "e_impulse_percent": impulse_percent,
    }
    for key, half_digit in (
        ("e_mgrf_rms_nm", 0.0005),
        ("e_fy_percent", 0.05),
        ("e_fx_percent", 0.05),
        ("e_impulse_percent", 0.05),
    ):
        assert abs(evaluated[key] - recorded[key]) <= half_digit * (1 + 1e-9), (key, evaluated[key], recorded[key])
    assert recorded["data_impulse_ns"] == pytest.approx(impulse(grf[:, 1]), abs=0.005)
    for label, y, threshold in (
        ("toe", kin.toe[:, 1], params.toe_threshold_y_m),
        ("ankle", kin.ankle[:, 1], params.ankle_threshold_y_m),
    ):
        assert np.min(np.abs(y - threshold)) > 1e-9, f"{label} threshold on a sample height"
    # the default fit: no per-cycle options in the recorded command
    gait_arg, out = (
        ("opensim_subject01", "configs/contact/opensim_subject01.yaml")
        if name == "opensim_subject01"
        else (f"{name}.csv", f"{name}_contact.yaml")
    )
    assert recorded["command"] == f"exo fit-grf --gait {gait_arg} --out {out}"
    assert params.toe_contact_after_heel
    assert errors["e_mgrf_rms_nm"] <= MGRF_BOUND_NM and fy_percent <= FY_BOUND_PERCENT, (errors, fy_percent)
    assert abs(impulse_percent) <= IMPULSE_BOUND_PERCENT, impulse_percent
    assert max(params.toe_stiffness_y_n_m, params.ankle_stiffness_y_n_m) <= ROLL_OVER_MAX_STIFFNESS_Y_N_M
    assert max(params.toe_damping_y_ns_m, params.ankle_damping_y_ns_m) <= MAX_DAMPING_Y_NS_M
    # no touch-down spike: on the reference motion the model's vertical force stays within 1.5 times
    # the recorded peak (the unbounded dampers' fit of sm2019_2014004_c4 reached 1.8 times)
    assert model_fy.max() <= 1.5 * grf[:, 1].max(), model_fy.max() / grf[:, 1].max()
