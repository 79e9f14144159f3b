"""Identification of the ground-contact constants (contact_fit) on synthetic and shipped gaits."""

from __future__ import annotations

import numpy as np
import pytest

from exo_env.paths import CONFIG_DIR
from exo_env.plant.contact import LINEAR_FIELDS, ContactParams
from exo_env.plant.contact_fit import (
    DEFAULT_SWING_CLEARANCE_M,
    ContactKinematics,
    FitWeights,
    chain_kinematics,
    evaluate_fit,
    fit_contact_model,
    swing_heights,
    write_contact_config,
)
from exo_env.plant.leg import LegParams

try:
    from exo_env.gait import GaitCycle, load_gait
except ImportError:  # the package's public names; the class itself lives in cycle.py
    from exo_env.gait.cycle import GaitCycle, load_gait

BELT, PERIOD, N = 1.2, 1.1, 220
LEG = LegParams().replace(foot_length_m=0.14, shank_length_m=0.43)
TRUE = ContactParams(
    toe_threshold_y_m=0.03,
    ankle_threshold_y_m=0.09,
    toe_stiffness_x_n_m=4000.0,
    toe_stiffness_y_n_m=40000.0,
    ankle_stiffness_x_n_m=6000.0,
    ankle_stiffness_y_n_m=50000.0,
    toe_damping_x_ns_m=150.0,
    toe_damping_y_ns_m=800.0,
    ankle_damping_x_ns_m=200.0,
    ankle_damping_y_ns_m=1500.0,
    blend_gain_1_m=12.0,
    blend_offset_m=0.05,
    ground_y_m=0.0,
)
# enough for these well-posed synthetic problems; the synthetic gait has the thesis's structure
FAST = dict(maxiter=25, popsize=10, toe_after_heel=False)
# the search box of the nonlinear constants held tight around the true ones: the bound acts on the
# linear solve alone
TIGHT = [(0.0299, 0.0301), (0.0899, 0.0901), (11.99, 12.01), (0.0499, 0.0501)]
# inside that box any point is as good as another for these tests (±0.3 % of the true constants):
# a short search of it suffices, the linear solve does the rest
TIGHT_FAST = dict(FAST, maxiter=3, popsize=5, polish_maxiter=200)


# ------------------------------------------------------------------ synthetic gait cycle
def band_limited(values: np.ndarray, harmonics: int = 12) -> np.ndarray:
    spectrum = np.fft.rfft(values)
    spectrum[harmonics + 1 :] = 0.0
    return np.fft.irfft(spectrum, n=values.size)


def spectral_derivative(values: np.ndarray, period: float) -> np.ndarray:
    freq = np.fft.rfftfreq(values.size, d=period / values.size)
    return np.fft.irfft(2j * np.pi * freq * np.fft.rfft(values), n=values.size)


def periodic_curve(s, knots, values):
    return band_limited(np.interp(s, knots, values, period=1.0))


def synthetic_gait(grf=None, cop=None, n=N) -> GaitCycle:
    """A rigid-chain walking cycle with LEG's segment lengths (heel strike at t = 0, stance ~60 %,
    the stance ankle moving backward at about the belt speed)."""
    s = np.arange(n) / n
    stride = BELT * PERIOD * 0.62
    ax = periodic_curve(s, [0.0, 0.62], [0.30, 0.30 - stride])
    ay = periodic_curve(s, [0.0, 0.05, 0.40, 0.6, 0.75, 0.93], [0.088, 0.080, 0.082, 0.11, 0.20, 0.11])
    phi1 = np.radians(periodic_curve(s, [0.0, 0.12, 0.42, 0.62, 0.8, 0.95], [185, 154, 154, 122, 140, 185]))
    phi2 = np.radians(periodic_curve(s, [0.0, 0.3, 0.62, 0.8], [100, 85, 60, 110]))
    phi3 = np.radians(periodic_curve(s, [0.0, 0.5, 0.75], [110, 80, 100]))
    ankle = np.column_stack([ax, ay])
    toe = ankle - LEG.foot_length_m * np.column_stack([np.cos(phi1), np.sin(phi1)])
    knee = ankle + LEG.shank_length_m * np.column_stack([np.cos(phi2), np.sin(phi2)])
    hip = knee + 0.45 * np.column_stack([np.cos(phi3), np.sin(phi3)])
    zero = np.zeros((n, 2))
    return GaitCycle(
        name="synthetic",
        t=s * PERIOD,
        hip=hip,
        knee=knee,
        ankle=ankle,
        toe=toe,
        grf=zero if grf is None else grf,
        cop=zero if cop is None else cop,
        belt_speed_m_s=BELT,
        subject_mass_kg=70.0,
        source="synthetic",
        license="CC0-1.0",
    )


def model_gait(params: ContactParams = TRUE, n: int = N) -> GaitCycle:
    """The synthetic cycle with the GRF and COP the model produces in steady state."""
    kin = chain_kinematics(synthetic_gait(n=n), LEG)
    ev = kin.tiled(2).evaluate(params)
    return synthetic_gait(ev.force[n:], ev.contact_point[n:], n=n)


def relative_errors(fitted: ContactParams, true: ContactParams) -> dict[str, float]:
    return {
        k: abs(v - getattr(true, k)) / abs(getattr(true, k))
        for k, v in fitted.to_dict().items()
        if getattr(true, k) != 0
    }


# --------------------------------------------------------------------------- kinematics
def test_chain_kinematics_reproduces_a_rigid_gait_and_its_velocities():
    gait = synthetic_gait()
    kin = chain_kinematics(gait, LEG)
    np.testing.assert_allclose(kin.ankle, gait.ankle, atol=1e-12)
    np.testing.assert_allclose(kin.toe, gait.toe, atol=1e-12)
    assert kin.period == pytest.approx(PERIOD) and kin.belt_speed == BELT
    # velocities against the exact (spectral) derivative of the band-limited ankle motion; the
    # toe is a nonlinear function of band-limited curves, so compare it more loosely
    exact_ankle = np.column_stack([spectral_derivative(gait.ankle[:, i], PERIOD) for i in range(2)])
    exact_toe = np.column_stack([spectral_derivative(gait.toe[:, i], PERIOD) for i in range(2)])
    scale = np.abs(exact_ankle).max()
    assert np.abs(kin.ankle_v - exact_ankle).max() < 0.01 * scale
    assert np.abs(kin.toe_v - exact_toe).max() < 0.03 * scale


def test_the_synthetic_cycle_exercises_both_contacts():
    gait = model_gait()
    kin = chain_kinematics(gait, LEG)
    stance = gait.grf[:, 1] > 0
    assert 0.5 < stance.mean() < 0.75
    assert (kin.toe[:, 1] < TRUE.toe_threshold_y_m).any() and (kin.ankle[:, 1] < TRUE.ankle_threshold_y_m).any()
    assert 600 < gait.grf[:, 1].max() < 2000 and gait.grf[:, 0].min() < -100 and gait.grf[:, 0].max() > 100


# --------------------------------------------------------------------------- recovery
def test_fit_recovers_known_constants_exactly_without_noise():
    params, report = fit_contact_model(model_gait(), LEG, **FAST)
    errors = relative_errors(params, TRUE)
    assert max(errors.values()) < 1e-4, errors
    assert params.ground_y_m == pytest.approx(TRUE.ground_y_m, abs=1e-12)
    assert report.e_mgrf_rms_nm < 1e-3 * report.data_mgrf_rms_nm
    assert report.e_fx_rms_n < 1e-3 * report.data_fx_rms_n and report.e_fy_rms_n < 1e-3 * report.data_fy_rms_n


@pytest.mark.parametrize("seed", [0, 1])
def test_fit_with_two_percent_noise_stays_close(seed):
    clean = model_gait()
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(clean.grf**2, axis=0))
    noisy = synthetic_gait(clean.grf + 0.02 * rms * rng.standard_normal(clean.grf.shape), clean.cop)
    params, report = fit_contact_model(noisy, LEG, **FAST)
    errors = relative_errors(params, TRUE)
    # thresholds and the blend offset within 2 %, the blend steepness within 5 %
    for key in ("toe_threshold_y_m", "ankle_threshold_y_m", "blend_offset_m"):
        assert errors[key] < 0.02, (key, errors[key])
    assert errors["blend_gain_1_m"] < 0.05
    # stiffnesses and dampings: within a few %; the vertical ankle pair trades off against the
    # ankle threshold (1 cm penetration: 0.1 mm of threshold = 1 % of stiffness), hence 6 %
    for key in LINEAR_FIELDS:
        assert errors[key] < 0.06, (key, errors[key])
    # the fitted model reproduces the clean GRF far better than the noise level
    kin = chain_kinematics(clean, LEG)
    ev = kin.tiled(2).evaluate(params)
    assert np.all(np.sqrt(np.mean((ev.force[N:] - clean.grf) ** 2, axis=0)) < 0.005 * rms)
    # and the report measures the residual against the noisy data, i.e. about the noise
    assert report.e_fy_rms_n == pytest.approx(0.02 * rms[1], rel=0.25)


def test_report_matches_an_independent_evaluation():
    gait = model_gait(TRUE.replace(toe_damping_y_ns_m=0.0))
    fitted, report = fit_contact_model(gait, LEG, **FAST)
    again = evaluate_fit(gait, LEG, fitted)
    assert again["e_mgrf_rms_nm"] == pytest.approx(report.e_mgrf_rms_nm, rel=1e-9, abs=1e-9)
    # the thesis constants (HuMoD frame) do not describe this gait: a large, finite error
    thesis = evaluate_fit(gait, LEG, ContactParams())
    assert np.isfinite(thesis["e_mgrf_rms_nm"]) and thesis["e_mgrf_rms_nm"] > 10 * max(report.e_mgrf_rms_nm, 0.1)
    m = report.model_moment - report.data_moment
    assert report.e_mgrf_rms_nm == pytest.approx(np.sqrt(np.mean(m**2)))
    assert fitted.toe_damping_y_ns_m < 1e-3 * TRUE.toe_damping_y_ns_m  # non-negative bound holds at 0


def test_weights_change_the_balance_between_force_and_moment():
    rng = np.random.default_rng(5)
    clean = model_gait()
    noisy = synthetic_gait(clean.grf * (1 + 0.1 * rng.standard_normal(clean.grf.shape)), clean.cop)
    # one fit each at exactly these weights (no targets: a refit would raise a missed channel's weight)
    _, moment_heavy = fit_contact_model(
        noisy, LEG, weights=FitWeights(1.0, 1.0, 20.0), bounds=TIGHT, targets=None, **TIGHT_FAST
    )
    _, force_heavy = fit_contact_model(
        noisy, LEG, weights=FitWeights(20.0, 20.0, 1.0), bounds=TIGHT, targets=None, **TIGHT_FAST
    )
    assert moment_heavy.e_mgrf_rms_nm < force_heavy.e_mgrf_rms_nm
    assert force_heavy.e_fy_rms_n < moment_heavy.e_fy_rms_n


def test_an_inactive_stiffness_bound_leaves_the_fit_bit_identical():
    gait = model_gait()
    free, free_report = fit_contact_model(
        gait, LEG, max_stiffness_y_n_m=None, bounds=TIGHT, targets=None, **TIGHT_FAST
    )  # the field's range
    bounded, report = fit_contact_model(
        gait, LEG, max_stiffness_y_n_m=1e6, bounds=TIGHT, targets=None, **TIGHT_FAST
    )  # above 4e4, 5e4
    assert bounded.to_dict() == free.to_dict()
    assert report.max_stiffness_y_n_m == 1e6 and free_report.max_stiffness_y_n_m == np.inf
    # inf (exo fit-grf --max-stiffness-y inf) is no bound, as None
    assert (
        fit_contact_model(gait, LEG, max_stiffness_y_n_m=np.inf, bounds=TIGHT, targets=None, **TIGHT_FAST)[0].to_dict()
        == free.to_dict()
    )


def test_an_active_stiffness_bound_caps_both_vertical_springs_at_the_best_bounded_solution():
    # the true model has k_y 4e4 (toe) and 5e4 N/m (ankle); bounded at 3e4, the ankle's sits on the bound
    gait = model_gait()
    cap = 3.0e4
    params, report = fit_contact_model(gait, LEG, max_stiffness_y_n_m=cap, bounds=TIGHT, targets=None, **TIGHT_FAST)
    assert params.toe_stiffness_y_n_m <= cap and params.ankle_stiffness_y_n_m <= cap
    assert params.ankle_stiffness_y_n_m == pytest.approx(cap, rel=1e-9)
    # the other six constants are not bounded by it (e.g. k_x stays at its true 4e3-6e3, not 0)
    assert params.toe_stiffness_x_n_m > 0 and params.ankle_stiffness_x_n_m > 0
    assert report.e_fy_rms_n > 1e-3 * report.data_fy_rms_n  # the exact model is out of reach
    # optimality against the model itself (no solver involved): moving any linear constant a little
    # within the bounds does not lower the weighted cost, the default weights' with the impulse term
    kin = chain_kinematics(gait, LEG)
    w = FitWeights()
    assert report.weights == w and w.impulse > 0
    data_m = report.data_moment

    def impulse(fy: np.ndarray) -> float:  # trapezoidal rule over the closed cycle
        return float(np.trapezoid(np.append(fy, fy[0]), dx=PERIOD / N))

    def cost(p: ContactParams) -> float:
        ev = kin.tiled(2).evaluate(p)
        r = [
            w.force_x * (ev.force[N:, 0] - gait.grf[:, 0]) / report.data_fx_rms_n,
            w.force_y * (ev.force[N:, 1] - gait.grf[:, 1]) / report.data_fy_rms_n,
            w.moment * (ev.knee_moment[N:] - data_m) / report.data_mgrf_rms_nm,
        ]
        relative_impulse = (impulse(ev.force[N:, 1]) - impulse(gait.grf[:, 1])) / impulse(gait.grf[:, 1])
        return float(sum(np.sum(x**2) for x in r)) + N * (w.impulse * relative_impulse) ** 2

    best = cost(params)
    assert best == pytest.approx(report.cost, rel=1e-9)
    for key in LINEAR_FIELDS:
        for step in (-0.01, 0.01):
            value = getattr(params, key) * (1 + step) if getattr(params, key) > 0 else 1.0 * (step > 0)
            if key in ("toe_stiffness_y_n_m", "ankle_stiffness_y_n_m"):
                value = min(value, cap)
            assert cost(params.replace(**{key: value})) >= best * (1 - 1e-9), key
    # the written config says the bound
    assert "bounded by 3e+04 N/m" in report.summary()


def test_an_active_damping_bound_caps_both_vertical_dampers():
    # the true model has c_y 800 (toe) and 1500 N·s/m (ankle); bounded at 1000, the ankle's sits on the bound
    gait = model_gait()
    cap = 1000.0
    params, report = fit_contact_model(gait, LEG, max_damping_y_ns_m=cap, bounds=TIGHT, targets=None, **TIGHT_FAST)
    assert params.toe_damping_y_ns_m <= cap and params.ankle_damping_y_ns_m == pytest.approx(cap, rel=1e-9)
    assert report.max_damping_y_ns_m == cap and "vertical dampings bounded by 1000 N·s/m" in report.summary()
    # the default bound (1e4 N·s/m) lies above both: the fit is that of the unbounded dampers
    free, _ = fit_contact_model(gait, LEG, max_damping_y_ns_m=None, bounds=TIGHT, targets=None, **TIGHT_FAST)
    default, _ = fit_contact_model(gait, LEG, bounds=TIGHT, targets=None, **TIGHT_FAST)
    assert default.to_dict() == free.to_dict()
    with pytest.raises(ValueError, match="max-damping-y"):
        fit_contact_model(gait, LEG, max_damping_y_ns_m=-1.0, **FAST)


@pytest.mark.parametrize("bad", [0.0, -1.0e5, float("nan")])
def test_a_bad_stiffness_bound_is_named(bad):
    with pytest.raises(ValueError, match="max-stiffness-y"):
        fit_contact_model(model_gait(), LEG, max_stiffness_y_n_m=bad, **FAST)


@pytest.mark.parametrize(
    "option, bad", [("maxiter", 0), ("popsize", 0), ("polish_maxiter", -1), ("polish_maxiter", 2.5), ("maxiter", True)]
)
def test_a_bad_search_budget_is_named(option, bad):
    with pytest.raises(ValueError, match=f"'{option}' must be an integer >= "):
        fit_contact_model(model_gait(), LEG, **{**TIGHT_FAST, option: bad})


def test_the_polish_only_improves_on_the_evolution():
    """Without the polish the fit is the evolution's best; the polish, however short, never ends
    worse (the search keeps the better of the two), and its iterations are recorded as an option."""
    from exo_env.plant.contact_fit import fit_options

    gait = model_gait()
    kwargs = dict(bounds=TIGHT, targets=None, **TIGHT_FAST)
    reports = {n: fit_contact_model(gait, LEG, **{**kwargs, "polish_maxiter": n})[1] for n in (0, 20, 200)}
    assert reports[200].cost <= reports[20].cost * (1 + 1e-9) <= reports[0].cost * (1 + 2e-9)
    assert reports[0].n_evaluations < reports[20].n_evaluations < reports[200].n_evaluations
    assert fit_options(polish_maxiter=0) == ["--polish-maxiter", "0"] and fit_options() == []


def test_fit_rejects_bad_data():
    gait = model_gait()
    bad = gait.grf.copy()
    bad[10, 0] = np.nan
    with pytest.raises(ValueError, match="grf"):
        fit_contact_model(synthetic_gait(bad, gait.cop), LEG, **FAST)
    with pytest.raises(ValueError, match="never positive"):
        fit_contact_model(synthetic_gait(), LEG, **FAST)


def test_swing_heights_count_mid_swing_dips_only():
    n = 100
    s = np.arange(n) / n
    grf = np.zeros((n, 2))
    grf[s < 0.6, 1] = 700.0  # stance for the first 60 %
    toe_y = 0.05 + 0.05 * np.sin(np.pi * (s - 0.6) / 0.4) ** 2  # lifts, then descends to touch-down
    toe_y[(s > 0.75) & (s < 0.85)] -= 0.03 * np.sin(np.pi * (s[(s > 0.75) & (s < 0.85)] - 0.75) / 0.1)  # a dip
    ankle_y = 0.09 + 0.1 * np.sin(np.pi * np.clip(s - 0.6, 0, None) / 0.4)  # no dip
    zeros = np.zeros((n, 2))
    kin = ContactKinematics(
        s, np.column_stack([s, toe_y]), zeros, np.column_stack([s, ankle_y]), zeros, zeros, s, 1.0, 1.0
    )
    toe, ankle = swing_heights(kin, grf)
    dip = (s > 0.75) & (s < 0.85)
    assert toe == pytest.approx(toe_y[dip].min()) and toe < toe_y[dip][0]
    assert ankle == np.inf


def test_an_empty_search_box_is_reported():
    with pytest.raises(ValueError, match="empty search box"):
        fit_contact_model(model_gait(), LEG, bounds=[(0.05, 0.04), (0.08, 0.1), (1, 100), (-0.1, 0.1)], **FAST)


# --------------------------------------------------------------------------- output
def test_written_config_round_trips_and_documents_the_fit(tmp_path):
    gait = model_gait()
    params, report = fit_contact_model(gait, LEG, source="synthetic", leg="test_leg", **FAST)
    path = write_contact_config(params, report, tmp_path / "contact" / "synthetic.yaml")
    text = path.read_text()
    assert "source gait: synthetic" in text and "test_leg" in text and "e_MGRF,rms" in text
    loaded = ContactParams.load(path)
    for key, value in params.to_dict().items():
        assert getattr(loaded, key) == pytest.approx(value, rel=1e-8, abs=1e-12)


def test_command_line_fit_writes_a_config(tmp_path, capsys):
    from exo_env.plant import contact_fit

    # a touch-down without dampers keeps the data's force continuous at the cycle boundary,
    # as the gait-file validation requires
    smooth = TRUE.replace(ankle_damping_x_ns_m=0.0, ankle_damping_y_ns_m=0.0)
    csv = model_gait(smooth).to_csv(tmp_path / "synthetic.csv")
    leg_yaml = tmp_path / "leg.yaml"
    leg_yaml.write_text("".join(f"{k}: {v}\n" for k, v in LEG.to_dict().items()))
    out = tmp_path / "fitted.yaml"
    short = ["--maxiter", "10", "--popsize", "8"]  # a shorter evolution suffices: the polish gives the digits
    code = contact_fit.main(["--gait", str(csv), "--leg", str(leg_yaml), "--out", str(out), *short])
    assert code == 0
    printed = capsys.readouterr().out
    assert "e_MGRF,rms" in printed and out.is_file()
    fitted = ContactParams.load(out)
    assert fitted.ankle_stiffness_y_n_m == pytest.approx(smooth.ankle_stiffness_y_n_m, rel=1e-3)
    assert contact_fit.main(["--gait", str(tmp_path / "missing.csv"), "--leg", str(leg_yaml)]) == 2


# --------------------------------------------------------------------------- shipped data
SHIPPED_CONTACT = CONFIG_DIR / "contact" / "opensim_subject01.yaml"
# Bound on the shipped fit's knee-moment error: the library's (tests/test_gait_library.py). The
# thesis's hand fit on HuMoD reached about 10 N·m.
SHIPPED_E_MGRF_BOUND_NM = 8.0


def test_shipped_contact_config_reproduces_the_default_gait():
    from exo_env.plant.contact_fit import _first_stance_sample

    gait = load_gait("opensim_subject01")
    leg = LegParams.load("opensim_subject01")
    params = ContactParams.load("opensim_subject01")
    errors = evaluate_fit(gait, leg, params)
    assert errors["e_mgrf_rms_nm"] < SHIPPED_E_MGRF_BOUND_NM, errors
    # the roll-over structure: the ankle threshold keeps the documented margin below the ankle's
    # mid-swing dip, the toe's the same margin below the toe's height at the recorded heel strike
    kin = chain_kinematics(gait, leg)
    _, ankle_swing = swing_heights(kin, np.asarray(gait.grf))
    assert params.toe_contact_after_heel
    assert params.ankle_threshold_y_m <= ankle_swing - DEFAULT_SWING_CLEARANCE_M + 1e-6
    toe_at_heel_strike = kin.toe[_first_stance_sample(np.asarray(gait.grf)), 1]
    assert params.toe_threshold_y_m <= toe_at_heel_strike - DEFAULT_SWING_CLEARANCE_M + 1e-6
    # the header records the same error
    assert f"e_MGRF,rms = {errors['e_mgrf_rms_nm']:.3f}" in SHIPPED_CONTACT.read_text()
    # the forces themselves: the model explains most of the measured vertical force and its impulse
    rms = np.sqrt(np.mean(np.asarray(gait.grf) ** 2, axis=0))
    assert errors["e_fy_rms_n"] < 0.3 * rms[1], errors
    assert errors["e_fx_rms_n"] < 0.5 * rms[0], errors
    assert abs(errors["model_impulse_ns"] / errors["data_impulse_ns"] - 1) < 0.05, errors
    # the thesis's HuMoD constants do not fit this data: identification is needed
    assert evaluate_fit(gait, leg, ContactParams())["e_mgrf_rms_nm"] > 2 * errors["e_mgrf_rms_nm"]


# --------------------------------------------------------------------------- linear solve
@pytest.mark.parametrize("after_heel", [False, True])
def test_the_regressor_columns_are_the_model_with_one_constant_set_to_one(after_heel):
    """The compiled columns against the model evaluated afresh (evaluate_contact, the env's
    function) with each linear constant 1 and the others 0, on the steady-state cycle."""
    from exo_env.plant.contact import CONTACT_ARRAY_FIELDS, evaluate_contact
    from exo_env.plant.contact_fit import _Problem

    gait = model_gait()
    kin = chain_kinematics(gait, LEG)
    w = FitWeights(1.5, 2.5, 3.5, 4.0)
    upper = np.full(len(LINEAR_FIELDS), 1e7)
    problem = _Problem(kin, gait.grf, gait.cop, 0.0, w, 1, upper, toe_after_heel=after_heel)
    outer = np.array([0.031, 0.091, 11.0, 0.04, 0.02, 0.03][: 6 if after_heel else 4])
    A = problem.regressor(outer)
    run = kin.tiled(2)
    scale = np.sqrt(np.mean(gait.grf**2, axis=0))
    dt = PERIOD / N
    impulse = dt * np.sum(gait.grf[:, 1])
    for j, name in enumerate(LINEAR_FIELDS):
        values = dict(
            toe_threshold_y_m=outer[0],
            ankle_threshold_y_m=outer[1],
            blend_gain_1_m=outer[2],
            blend_offset_m=outer[3],
            heel_cop_offset_m=outer[4] if after_heel else 0.0,
            toe_cop_offset_m=outer[5] if after_heel else 0.0,
            toe_contact_after_heel=after_heel,
        )
        values.update({f: 0.0 for f in LINEAR_FIELDS})
        values[name] = 1.0
        C = np.array([float(values.get(f, 0.0)) for f in CONTACT_ARRAY_FIELDS])
        ev = evaluate_contact(run.t, run.toe, run.toe_v, run.ankle, run.ankle_v, run.hip_x, BELT, C, knee=run.knee)
        fx, fy, m = ev.force[N:, 0], ev.force[N:, 1], ev.knee_moment[N:]
        np.testing.assert_allclose(A[:N, j], w.force_x * fx / scale[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(A[N : 2 * N, j], w.force_y * fy / scale[1], rtol=0, atol=1e-12)
        np.testing.assert_allclose(A[2 * N : 3 * N, j], w.moment * m / problem.scale[2], rtol=0, atol=1e-12)
        # the impulse row: the weight times sqrt(n) times the column's impulse relative to the data's
        expected = w.impulse * np.sqrt(N) * np.trapezoid(np.append(fy, fy[0]), dx=dt) / impulse
        assert A[3 * N, j] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_the_triangular_reduction_keeps_the_least_squares_problem():
    from exo_env.plant.contact_fit import _householder_reduce, _residual_sq

    rng = np.random.default_rng(3)
    a = rng.standard_normal((301, 8)) * np.logspace(0, 3, 8)  # columns of very different scales
    b = rng.standard_normal(301)
    r, z = _householder_reduce(a, b)
    assert np.allclose(np.tril(r, -1), 0.0)
    x_ref = np.linalg.lstsq(a, b, rcond=None)[0]
    np.testing.assert_allclose(np.linalg.solve(r, z), x_ref, rtol=1e-9)
    # |a x - b|^2 - |R x - z|^2 is the same constant for every x
    offsets = [np.sum((a @ x - b) ** 2) - np.sum((r @ x - z) ** 2) for x in rng.standard_normal((5, 8))]
    np.testing.assert_allclose(offsets, offsets[0], rtol=1e-9)
    x = rng.standard_normal(8)
    assert _residual_sq(a, x, b) == pytest.approx(np.sum((a @ x - b) ** 2), rel=1e-12)


# --------------------------------------------------------------------------- impulse
def test_the_reported_impulse_is_the_trapezoidal_integral_of_the_vertical_force():
    gait = model_gait()
    params, report = fit_contact_model(
        gait, LEG, max_stiffness_y_n_m=3.0e4, bounds=TIGHT, targets=None, **TIGHT_FAST
    )  # not the exact model
    dt = PERIOD / N

    def impulse(fy):  # the closed periodic cycle: the sample after the last is the first
        return np.trapezoid(np.append(fy, fy[0]), dx=dt)

    assert report.data_impulse_ns == pytest.approx(impulse(gait.grf[:, 1]), rel=1e-12)
    assert report.model_impulse_ns == pytest.approx(impulse(report.model_force[:, 1]), rel=1e-12)
    error = 100 * (impulse(report.model_force[:, 1]) - impulse(gait.grf[:, 1])) / impulse(gait.grf[:, 1])
    assert report.impulse_error_percent == pytest.approx(error, rel=1e-9)
    again = evaluate_fit(gait, LEG, params)
    assert again["model_impulse_ns"] == pytest.approx(report.model_impulse_ns, rel=1e-12)
    assert again["data_impulse_ns"] == pytest.approx(report.data_impulse_ns, rel=1e-12)
    assert "impulse" in report.summary()


def test_the_impulse_weight_closes_the_impulse_gap():
    # vertical springs bounded below the true ones (4e4, 5e4 N/m): the least-squares fit of the
    # force samples alone then carries too little vertical impulse
    gait = model_gait()
    fits = {
        w: fit_contact_model(
            gait,
            LEG,
            weights=FitWeights(1.0, 1.0, 2.0, w),
            max_stiffness_y_n_m=3.0e4,
            bounds=TIGHT,
            targets=None,
            **TIGHT_FAST,
        )[1]
        for w in (0.0, 30.0)
    }
    assert fits[0.0].impulse_error_percent < -5.0, fits[0.0].impulse_error_percent
    assert abs(fits[30.0].impulse_error_percent) < 0.5
    # paid for with the sample residuals, which the fit without the term minimises
    w = fits[30.0]
    impulse_part = (30.0 * np.sqrt(N) * (w.model_impulse_ns - w.data_impulse_ns) / w.data_impulse_ns) ** 2
    assert w.cost - impulse_part >= fits[0.0].cost * (1 - 1e-9)


@pytest.mark.parametrize(
    "field, value", [("impulse", -1.0), ("force_y", float("nan")), ("moment", 1e4), ("force_x", float("inf"))]
)
def test_a_bad_weight_is_named(field, value):
    with pytest.raises(ValueError, match=field):
        FitWeights(**{field: value})


def test_weights_of_nothing_are_refused():
    with pytest.raises(ValueError, match="all 0"):
        FitWeights(0.0, 0.0, 0.0, 1.0)


# --------------------------------------------------------------------------- quality targets
def test_a_missed_target_raises_its_weight_until_it_is_met():
    from exo_env.plant.contact_fit import FitTargets, reweighted

    gait = model_gait()
    start = FitWeights(1.0, 1.0, 2.0, 1.0)
    targets = FitTargets(30.0, 8.0, 1.0)
    # springs too soft: the impulse falls short (the nonlinear constants' box tight: the weights' effect alone)
    kwargs = dict(weights=start, max_stiffness_y_n_m=3.0e4, bounds=TIGHT, **TIGHT_FAST)
    first, once = fit_contact_model(gait, LEG, targets=None, **kwargs)
    assert abs(once.impulse_error_percent) > 1.0 and once.reweights == 0 and once.targets is None
    params, report = fit_contact_model(gait, LEG, targets=targets, **kwargs)
    assert report.reweights == 1 and report.initial_weights == start and report.targets == targets
    assert abs(report.impulse_error_percent) <= 1.0  # met by the second fit
    # only the missed channel's weight was raised, by (error / target)^2 rounded to 2 digits
    ratio = abs(once.impulse_error_percent) / targets.impulse_percent
    assert report.weights == FitWeights(1.0, 1.0, 2.0, float(f"{ratio**2:.2g}"))
    assert reweighted(FitWeights(1.0, 1.0, 2.0, 6.0), FitTargets(30.0, 8.0, 1.0), once).impulse == float(
        f"{6.0 * float(f'{ratio**2:.2g}'):.3g}"
    )
    assert "met; weights raised from 1/1/2/1" in report.summary()
    # seed-reproducible: the same call gives the same constants
    again, _ = fit_contact_model(gait, LEG, targets=None, **kwargs)
    assert again.to_dict() == first.to_dict()


def test_unreachable_targets_keep_the_closest_fit():
    from exo_env.plant.contact_fit import MAX_REWEIGHTS, FitTargets

    targets = FitTargets(0.01, 0.01, 0.01)  # no fit of the bounded model gets there
    # the nonlinear constants' box held tight (TIGHT): each of the refits is a linear solve or two
    _, report = fit_contact_model(
        model_gait(), LEG, max_stiffness_y_n_m=3.0e4, targets=targets, bounds=TIGHT, **TIGHT_FAST
    )
    assert 0 <= report.reweights <= MAX_REWEIGHTS and "missed" in report.summary()


def test_reweighted_raises_only_the_missed_channels():
    from exo_env.plant.contact_fit import MAX_FIT_WEIGHT, MIN_REWEIGHT_FACTOR, FitTargets, reweighted

    _, report = fit_contact_model(
        model_gait(), LEG, max_stiffness_y_n_m=3.0e4, bounds=TIGHT, targets=None, **TIGHT_FAST
    )
    fy, m, imp = report.fy_error_percent, report.e_mgrf_rms_nm, abs(report.impulse_error_percent)
    w = FitWeights(1.0, 2.0, 3.0, 4.0)
    # F_y at twice its target: x4; M 10 % over: the least factor; the impulse met: unchanged
    targets = FitTargets(fy / 2.0, m / 1.1, min(100.0, 2.0 * imp))
    assert reweighted(w, targets, report) == FitWeights(1.0, 8.0, 3.0 * MIN_REWEIGHT_FACTOR, 4.0)
    assert reweighted(FitWeights(1.0, 0.0, 3.0, 4.0), targets, report).force_y == 0.0  # left out stays out
    assert reweighted(FitWeights(1.0, 600.0, 3.0, 4.0), targets, report).force_y == MAX_FIT_WEIGHT


def test_weights_between_is_the_geometric_mean_per_channel():
    from exo_env.plant.contact_fit import weights_between

    assert weights_between(FitWeights(1.0, 3.0, 3.0, 6.0), FitWeights(1.0, 12.0, 3.0, 6.0)) == FitWeights(
        1.0, 6.0, 3.0, 6.0
    )
    assert weights_between(FitWeights(1.0, 4.5, 2.0, 0.0), FitWeights(1.0, 6.75, 8.0, 5.0)) == FitWeights(
        1.0, float(f"{(4.5 * 6.75) ** 0.5:.3g}"), 4.0, 0.0
    )


@pytest.mark.parametrize("field", ["fy_percent", "mgrf_nm", "impulse_percent"])
@pytest.mark.parametrize("bad", [0.0, -5.0, 101.0, float("nan")])
def test_a_bad_target_is_named(field, bad):
    from exo_env.plant.contact_fit import FitTargets

    with pytest.raises(ValueError, match=field):
        FitTargets(**{field: bad})
