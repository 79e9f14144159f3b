"""GaitCycle: file format, validation errors, derivatives, segment angles (synthetic data)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from exo_env.gait import COLUMNS, GaitCycle, GaitDataError, list_shipped_gaits, load_gait
from exo_env.gait.synthetic import synthetic_angles, synthetic_cycle


def write(tmp_path: Path, cycle: GaitCycle | None = None, name: str = "walk") -> Path:
    return (cycle or synthetic_cycle()).to_csv(tmp_path / f"{name}.csv")


def edit_csv(path: Path, edit) -> None:
    lines = path.read_text().splitlines()
    path.write_text("\n".join(edit(lines)) + "\n")


def replaced(cycle: GaitCycle, **changes) -> GaitCycle:
    fields = {f: getattr(cycle, f) for f in ("t", "hip", "knee", "ankle", "toe", "grf", "cop")}
    fields.update(changes)
    return GaitCycle(
        name=cycle.name,
        belt_speed_m_s=cycle.belt_speed_m_s,
        subject_mass_kg=cycle.subject_mass_kg,
        source=cycle.source,
        license=cycle.license,
        meta=cycle.meta,
        **fields,
    )


def expect_error(path: Path, *words: str) -> None:
    with pytest.raises(GaitDataError) as info:
        load_gait(path)
    message = str(info.value)
    assert path.name in message or path.with_suffix(".json").name in message, message
    for word in words:
        assert word.lower() in message.lower(), message


def test_round_trip_is_exact(tmp_path):
    cycle = synthetic_cycle()
    loaded = load_gait(write(tmp_path, cycle))
    for field in ("t", "hip", "knee", "ankle", "toe", "grf", "cop"):
        assert np.array_equal(getattr(loaded, field), getattr(cycle, field)), field
    assert loaded.belt_speed_m_s == cycle.belt_speed_m_s
    assert loaded.meta["description"] == cycle.meta["description"]
    assert loaded.name == "walk"
    # writing the loaded cycle again gives the same text
    again = loaded.to_csv(tmp_path / "again.csv")
    assert again.read_text() == (tmp_path / "walk.csv").read_text()


def test_header_is_the_documented_format(tmp_path):
    header = write(tmp_path).read_text().splitlines()[0]
    assert tuple(header.split(",")) == COLUMNS


def test_time_base_properties():
    cycle = synthetic_cycle(n=200, period_s=1.2)
    assert cycle.n_samples == 200
    assert cycle.dt_s == pytest.approx(0.006)
    assert cycle.period_s == pytest.approx(1.2)


def test_arrays_are_read_only():
    cycle = synthetic_cycle()
    with pytest.raises(ValueError):
        cycle.knee[0, 0] = 1.0


def test_derivative_against_analytic_harmonics():
    cycle = synthetic_cycle(n=200, period_s=1.0)
    w = 2 * np.pi * 3.0  # 3 Hz harmonic
    f = np.sin(w * cycle.t)
    np.testing.assert_allclose(cycle.derivative(f), w * np.cos(w * cycle.t), atol=2e-4 * w)
    np.testing.assert_allclose(cycle.derivative(f, 2), -(w**2) * f, atol=2e-4 * w**2)
    np.testing.assert_allclose(cycle.derivative(f, 3), -(w**3) * np.cos(w * cycle.t), atol=1e-3 * w**3)
    np.testing.assert_array_equal(cycle.derivative(f, 0), f)
    # along axis 0 of a 2-D array
    both = cycle.derivative(np.column_stack([f, 2 * f]))
    np.testing.assert_allclose(both[:, 1], 2 * both[:, 0])


def test_derivative_rejects_wrong_length():
    cycle = synthetic_cycle()
    with pytest.raises(ValueError):
        cycle.derivative(np.zeros(cycle.n_samples + 1))


def test_segment_angles_match_construction():
    cycle = synthetic_cycle()
    expected = synthetic_angles(cycle.t, cycle.period_s)
    angles = cycle.segment_angles()
    for key in ("phi1", "phi2", "phi3", "psi"):
        np.testing.assert_allclose(angles[key], expected[key], atol=1e-12, err_msg=key)


def test_standing_straight_is_pi_over_two():
    n = 100
    t = np.arange(n) * 0.01
    col = lambda x, y: np.column_stack([np.full(n, x), np.full(n, y)])  # noqa: E731
    grf = np.column_stack([np.zeros(n), np.where(t < 0.6, 700.0, 0.0)])
    cycle = GaitCycle(
        name="stand",
        t=t,
        hip=col(0, 0.9),
        knee=col(0, 0.45),
        ankle=col(0, 0.05),
        toe=col(0.13, 0.0),
        grf=grf,
        cop=col(0.05, 0),
        belt_speed_m_s=0,
        subject_mass_kg=70,
        source="s",
        license="l",
    )
    a = cycle.segment_angles()
    np.testing.assert_allclose(a["phi2"], np.pi / 2)
    np.testing.assert_allclose(a["phi3"], np.pi / 2)
    np.testing.assert_allclose(a["psi"], np.pi)
    np.testing.assert_allclose(a["phi1"], np.pi - np.arctan2(0.05, 0.13))


def test_time_scaled_keeps_samples_and_belt():
    cycle = synthetic_cycle()
    slow = cycle.time_scaled(1.25)
    assert slow.period_s == pytest.approx(1.25 * cycle.period_s)
    np.testing.assert_array_equal(slow.knee, cycle.knee)
    assert slow.belt_speed_m_s == cycle.belt_speed_m_s
    np.testing.assert_allclose(slow.derivative(slow.knee), cycle.derivative(cycle.knee) / 1.25)
    with pytest.raises(ValueError):
        cycle.time_scaled(0.0)


def test_shipped_list_and_unknown_name():
    assert "opensim_subject01" in list_shipped_gaits()
    with pytest.raises(GaitDataError, match="no shipped gait cycle named 'nope'"):
        load_gait("nope")


def test_missing_file(tmp_path):
    with pytest.raises(GaitDataError, match="not found"):
        load_gait(tmp_path / "absent.csv")


# ------------------------------------------------------------------ malformed CSV files
@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda L: [L[0].replace(",cop_y", "")] + [r.rsplit(",", 1)[0] for r in L[1:]], ("missing column", "cop_y")),
        (lambda L: [L[0] + ",extra"] + [r + ",1" for r in L[1:]], ("unexpected column", "extra")),
        (lambda L: [L[0].replace("hip_x", "hipx")] + L[1:], ("missing column", "hipx")),
        (lambda L: [L[0].replace("cop_y", "cop_x")] + L[1:], ("duplicated",)),
        (lambda L: L[:5] + [L[5].replace(L[5].split(",")[3], "abc", 1)] + L[6:], ("line 6", "non-numeric", "'abc'")),
        (lambda L: L[:5] + [L[5].replace(L[5].split(",")[3], "nan", 1)] + L[6:], ("nan",)),
        (lambda L: L[:5] + [L[5].replace(L[5].split(",")[3], "inf", 1)] + L[6:], ("inf",)),
        (lambda L: L[:5] + [L[5] + ",3"] + L[6:], ("line 6 has 14 fields", "header has 13", "comma-separated")),
        (lambda L: [r.replace(",", ";") for r in L], ("line 1", "';'", "commas", "t,hip_x,hip_y")),
        (lambda L: [r.replace(",", "\t") for r in L], ("line 1", "tabs", "commas")),
        (lambda L: L[:41], ("too few rows",)),
        (lambda L: [L[0]], ("too few rows",)),
    ],
    ids=[
        "missing",
        "extra",
        "misnamed",
        "duplicated",
        "non-numeric",
        "nan",
        "inf",
        "row-length",
        "semicolons",
        "tabs",
        "few-rows",
        "no-rows",
    ],
)
def test_malformed_csv(tmp_path, edit, words):
    path = write(tmp_path)
    edit_csv(path, edit)
    expect_error(path, *words)


def test_empty_file(tmp_path):
    path = write(tmp_path)
    path.write_text("")
    expect_error(path, "empty")


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda c: {"t": c.t[[0, 2, 1] + list(range(3, c.n_samples))]}, ("non-monotone",)),
        (lambda c: {"t": c.t + np.where(np.arange(c.n_samples) == 50, 1e-4, 0)}, ("non-uniform",)),
        (lambda c: {"t": c.t + 0.01}, ("t[0]",)),
        (lambda c: {k: getattr(c, k) * 1000 for k in ("hip", "knee", "ankle", "toe", "cop")}, ("millimetres",)),
        (lambda c: {"grf": c.grf / 1000}, ("kn",)),
        (lambda c: {"grf": c.grf * 0.2}, ("kn",)),
        (lambda c: {"grf": c.grf * 0.0}, ("no stance",)),
        (lambda c: {"grf": c.grf + np.array([0.0, 300.0])}, ("no swing",)),
        (
            lambda c: {
                "ankle": c.knee + 0.3 * (c.ankle - c.knee),
                "toe": c.knee + 0.3 * (c.ankle - c.knee) + (c.toe - c.ankle),
            },
            ("implausible", "knee-ankle"),
        ),
        (lambda c: {"hip": c.knee + 1.8 * (c.hip - c.knee)}, ("implausible", "hip-knee")),
        (
            lambda c: {
                k: getattr(c, k) + np.column_stack([1.2 * c.t, 0 * c.t]) for k in ("hip", "knee", "ankle", "toe", "cop")
            },
            ("not periodic", "periodic_blend"),
        ),
    ],
    ids=[
        "non-monotone",
        "non-uniform",
        "t0",
        "mm",
        "kN",
        "low-peak",
        "no-stance",
        "no-swing",
        "short-shank",
        "long-thigh",
        "non-periodic",
    ],
)
def test_invalid_cycles(tmp_path, change, words):
    cycle = synthetic_cycle()
    path = write(tmp_path, replaced(cycle, **change(cycle)))
    expect_error(path, *words)


def test_low_sampling_rate(tmp_path):
    path = write(tmp_path, synthetic_cycle(n=60, period_s=1.2))  # 50 Hz
    expect_error(path, "sampling rate", "too low")


def test_non_periodic_end_jump(tmp_path):
    cycle = synthetic_cycle()
    knee = cycle.knee.copy()
    knee[-1] += [0.05, 0.0]  # the last sample no longer leads back to the first
    expect_error(write(tmp_path, replaced(cycle, knee=knee)), "not periodic", "knee_x")


# ------------------------------------------------------------------ the JSON sidecar
def test_missing_sidecar(tmp_path):
    path = write(tmp_path)
    path.with_suffix(".json").unlink()
    expect_error(path, "missing json sidecar")


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda m: m.pop("belt_speed_m_s"), ("missing key", "belt_speed_m_s")),
        (lambda m: m.pop("license"), ("missing key", "license")),
        (lambda m: m.update(belt_speed_m_s=-0.5), ("belt_speed_m_s", ">= 0")),
        (lambda m: m.update(subject_mass_kg=5), ("subject_mass_kg", "[10, 300]")),
        (lambda m: m.update(subject_mass_kg=72600), ("subject_mass_kg",)),
        (lambda m: m.update(subject_mass_kg="72"), ("subject_mass_kg", "number")),
        (lambda m: m.update(source=3), ("source", "string")),
        (lambda m: m.update(license=""), ("license", "string")),
    ],
    ids=["no-belt", "no-license", "neg-belt", "light", "heavy", "mass-str", "source-int", "license-empty"],
)
def test_invalid_sidecar(tmp_path, change, words):
    path = write(tmp_path)
    sidecar = path.with_suffix(".json")
    meta = json.loads(sidecar.read_text())
    change(meta)
    sidecar.write_text(json.dumps(meta))
    expect_error(path, *words)


def test_sidecar_not_json(tmp_path):
    path = write(tmp_path)
    path.with_suffix(".json").write_text("{belt_speed: 1")
    expect_error(path, "not valid json")
