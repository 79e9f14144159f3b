"""Bring-your-own-gait: the contact fit on gaits unlike the shipped one, and the leg a gait uses."""

from __future__ import annotations

import dataclasses

import gait_variants as gv
import numpy as np
import pytest

from exo_env.gait import load_gait
from exo_env.plant.contact_fit import chain_kinematics, fit_contact_model
from exo_env.plant.leg import LegParams, resolve_gait_leg

FAST = dict(
    maxiter=8, popsize=6, polish_maxiter=200
)  # a usable fit in about a second; the shipped fit uses the defaults
LEG = LegParams.load("opensim_subject01")


def _rise_and_dip(gait, point: str) -> tuple[float, float]:
    """(lowest height, lowest mid-swing dip) of the chain's toe or ankle, from the arrays by hand."""
    kin = chain_kinematics(gait, LEG)
    y = getattr(kin, point)[:, 1]
    swing = np.asarray(gait.grf)[:, 1] <= 0.02 * np.asarray(gait.grf)[:, 1].max()
    inner = swing & np.roll(swing, 1) & np.roll(swing, -1)
    dips = [y[i] for i in np.flatnonzero(inner) if y[i] < y[i - 1] and y[i] <= y[(i + 1) % y.size]]
    return float(y.min()), float(min(dips))


def test_a_walker_with_little_swing_clearance_gets_a_fit():
    # 2 cm more pelvic drop in swing: the toe joint then rises only ~6 mm from stance to its mid-swing dip
    gait = gv.swing_lowered(0.02)
    toe_low, toe_dip = _rise_and_dip(gait, "toe")
    assert 0.002 < toe_dip - toe_low < 0.01
    # the fixed 1 cm margin of the first version leaves no threshold range: the failure users met
    # (with the thesis's structure, whose toe threshold lies below the toe's mid-swing dip)
    with pytest.raises(ValueError, match="empty search box"):
        fit_contact_model(gait, LEG, swing_clearance_m=0.01, toe_after_heel=False, **FAST)
    params, report = fit_contact_model(gait, LEG, toe_after_heel=False, targets=None, **FAST)
    # the data-chosen margins: half of each point's rise from stance to mid-swing, at most 1 cm
    ankle_low, ankle_dip = _rise_and_dip(gait, "ankle")
    expected_toe = 0.5 * (toe_dip - toe_low)
    assert report.required_clearance_m[0] == pytest.approx(expected_toe, rel=1e-9)
    assert report.required_clearance_m[1] == pytest.approx(min(0.01, 0.5 * (ankle_dip - ankle_low)), rel=1e-9)
    assert params.toe_threshold_y_m <= toe_dip - expected_toe + 1e-9
    assert params.toe_threshold_y_m >= toe_low - 1e-9
    assert np.isfinite(report.e_mgrf_rms_nm) and report.e_mgrf_rms_nm < report.data_mgrf_rms_nm
    assert report.fy_error_percent == pytest.approx(100 * report.e_fy_rms_n / report.data_fy_rms_n)


def test_a_foot_as_low_in_swing_as_in_stance_is_a_clear_error():
    gait = gv.swing_lowered(0.03)  # the toe dips below its stance height in swing
    with pytest.raises(ValueError, match="toe joint .* mid-swing"):
        fit_contact_model(gait, LEG, **FAST)


@pytest.mark.parametrize("factor", [0.85, 1.2])
def test_time_scaled_gaits_fit(factor):
    gait = gv.time_scaled(factor)
    params, report = fit_contact_model(gait, LEG, **FAST)
    # heights do not change with cadence: the margins stay the 1 cm default
    assert report.required_clearance_m == pytest.approx((0.01, 0.01))
    assert report.toe_swing_clearance_m >= 0.01 - 1e-9 and report.ankle_swing_clearance_m >= 0.01 - 1e-9
    assert report.e_mgrf_rms_nm < 0.6 * report.data_mgrf_rms_nm
    assert report.fy_error_percent < 60.0


def test_another_body_mass_scales_the_fit_exactly():
    # every residual channel is divided by its data rms (the impulse by the data's impulse), so the
    # scaled problem is the same problem: same thresholds, stiffnesses and dampings times the mass
    # ratio, errors times the mass ratio. One fit each: the quality target on e_MGRF is in N·m, so
    # the refits for it may differ between the masses; the stiffness and damping bounds are lifted
    # for the same reason
    base, heavy = load_gait("opensim_subject01"), gv.mass_scaled(85.0)
    ratio = 85.0 / base.subject_mass_kg
    unscaled = dict(targets=None, max_stiffness_y_n_m=None, max_damping_y_ns_m=None, **FAST)
    p0, r0 = fit_contact_model(base, LEG, **unscaled)
    p1, r1 = fit_contact_model(heavy, LEG, **unscaled)
    assert p1.toe_threshold_y_m == pytest.approx(p0.toe_threshold_y_m, abs=1e-9)
    assert p1.ankle_stiffness_y_n_m == pytest.approx(ratio * p0.ankle_stiffness_y_n_m, rel=1e-5)
    assert r1.e_mgrf_rms_nm == pytest.approx(ratio * r0.e_mgrf_rms_nm, rel=1e-5)
    assert r1.fy_error_percent == pytest.approx(r0.fy_error_percent, rel=1e-5)


def test_command_line_fit_on_a_users_gait_reports_the_forces_and_the_leg(tmp_path, capsys):
    from exo_harness.cli import main

    csv = gv.write(gv.swing_lowered(0.02), tmp_path)  # sidecar names the shipped leg 'opensim_subject01'
    out = tmp_path / "contact.yaml"
    assert (
        main(
            [
                "fit-grf",
                "--gait",
                str(csv),
                "--out",
                str(out),
                "--maxiter",
                "8",
                "--popsize",
                "6",
                "--polish-maxiter",
                "200",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "leg 'opensim_subject01' (sidecar 'leg_params'" in printed
    assert "% of the data's vertical force rms" in printed and "% of the data's fore-aft force rms" in printed
    assert "% of the data's rms" in out.read_text()
    assert '"contact_params": "contact.yaml"' in printed  # how to make it the gait's default
    # the old fixed margin, now a CLI option, reproduces the failure with a message naming the heights
    argv = ["fit-grf", "--gait", str(csv), "--out", str(tmp_path / "x.yaml"), "--swing-clearance", "0.01"]
    assert main(argv + ["--toe-contact", "free"]) == 2
    assert "empty search box" in capsys.readouterr().err


def test_fit_grf_help_lists_the_fit_options(capsys):
    from exo_harness.cli import main

    with pytest.raises(SystemExit):
        main(["fit-grf", "--help"])
    text = capsys.readouterr().out
    for option in (
        "--swing-clearance",
        "--weight-moment",
        "--weight-impulse",
        "--targets",
        "--no-targets",
        "--max-stiffness-y",
        "--toe-contact",
        "--warmup-cycles",
        "--ground-y",
        "--bounds",
        "--maxiter",
        "--popsize",
        "--polish-maxiter",
        "--seed",
        "--leg",
    ):
        assert option in text


# ------------------------------------------------------------------------- the gait's leg
def _without_leg(tmp_path):
    g = load_gait("opensim_subject01")
    meta = {k: v for k, v in g.meta.items() if k != "leg_params"}
    return gv.write(dataclasses.replace(g, name="noleg", meta=meta), tmp_path)


def test_a_gait_without_leg_params_uses_the_default_leg_everywhere(tmp_path, capsys):
    from exo_env.env import KneeExoEnv
    from exo_harness.cli import main

    csv = _without_leg(tmp_path)
    leg, note = resolve_gait_leg(load_gait(csv))
    humod = LegParams.load("thesis_humod")
    assert leg.to_dict() == humod.to_dict() and "thesis_humod" in note and "no 'leg_params'" in note
    env = KneeExoEnv(gait=str(csv), grf="data")
    assert env.nominal_leg.to_dict() == humod.to_dict()
    # fit-grf used to read the gait CSV as the leg file here ("expected a mapping")
    out = tmp_path / "c.yaml"
    assert (
        main(
            [
                "fit-grf",
                "--gait",
                str(csv),
                "--out",
                str(out),
                "--maxiter",
                "4",
                "--popsize",
                "5",
                "--polish-maxiter",
                "200",
            ]
        )
        == 0
    )
    assert "leg 'thesis_humod' (default" in capsys.readouterr().out
    assert "leg parameters: thesis_humod" in out.read_text()


def test_a_relative_leg_params_path_resolves_against_the_sidecar_folder(tmp_path, monkeypatch):
    from exo_env.env import KneeExoEnv

    folder = tmp_path / "walker"
    (folder / "legs").mkdir(parents=True)
    own = LEG.replace(shank_length_m=0.47, foot_length_m=0.15)
    (folder / "legs" / "walker.yaml").write_text("".join(f"{k}: {v!r}\n" for k, v in own.to_dict().items()))
    g = load_gait("opensim_subject01")
    csv = gv.write(dataclasses.replace(g, name="walker"), folder, meta={"leg_params": "legs/walker.yaml"})
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the path must not depend on the current directory
    leg, note = resolve_gait_leg(load_gait(csv))
    assert leg.shank_length_m == 0.47 and leg.foot_length_m == 0.15 and "legs/walker.yaml" in note
    assert KneeExoEnv(gait=str(csv), grf="data").nominal_leg.shank_length_m == 0.47
    # a missing file names the sidecar key and the resolved path
    csv2 = gv.write(dataclasses.replace(g, name="walker2"), folder, meta={"leg_params": "legs/none.yaml"})
    with pytest.raises(Exception, match="walker2.json: sidecar key 'leg_params'.*legs/none.yaml"):
        resolve_gait_leg(load_gait(csv2))


def test_a_sidecar_contact_params_path_is_the_gaits_default_contact_model(tmp_path, monkeypatch):
    from exo_env.env import KneeExoEnv
    from exo_env.plant.contact import ContactParams

    folder = tmp_path / "walker"
    folder.mkdir()
    own = ContactParams.load("opensim_subject01").replace(toe_stiffness_y_n_m=12345.0)
    (folder / "contact.yaml").write_text("".join(f"{k}: {v!r}\n" for k, v in own.to_dict().items()))
    g = load_gait("opensim_subject01")
    csv = gv.write(dataclasses.replace(g, name="walker"), folder, meta={"contact_params": "contact.yaml"})
    monkeypatch.chdir(tmp_path)
    assert KneeExoEnv(gait=str(csv)).contact.toe_stiffness_y_n_m == 12345.0
    # without the key a user's gait has no fitted model: the error says how to get one
    bare = gv.write(dataclasses.replace(g, name="bare"), folder)
    with pytest.raises(ValueError, match="contact_params"):
        KneeExoEnv(gait=str(bare))
