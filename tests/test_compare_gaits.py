"""``exo compare --gaits``: several gaits in one comparison, per gait and over gaits."""

from __future__ import annotations

import gait_variants as gv
import numpy as np
import pytest
from compare_outputs import read_aggregate, read_summary

from exo_harness.compare_gaits import OVER_GAITS, over_gaits, plot_over_gaits, run_compare_gaits
from exo_harness.request import expand_gaits

SETTINGS = dict(controllers=["nearest-level"], scenarios=["nominal"], seeds=2, jobs=2, progress=None)


@pytest.fixture(scope="module")
def two_gaits(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gaits")
    # a slower copy of the shipped gait; its sidecar names the shipped contact model
    slow = gv.write(gv.time_scaled(1.2), folder, meta={"contact_params": "opensim_subject01"})
    out = folder / "cmp"
    # figures: the per-gait run figures are the single-gait ones (tested there); the over-gaits one below
    res = run_compare_gaits(out, ["opensim_subject01", str(slow)], figures=False, **SETTINGS)
    return out, res, slow


def test_per_gait_folders_have_the_single_gait_layout(two_gaits):
    out, _, slow = two_gaits
    for name in ("opensim_subject01", slow.stem):
        files = {p.name for p in (out / name).iterdir()}
        assert {"summary.md", "summary.csv", "summary.json", "aggregate.json", "traces"} <= files
        assert len(list((out / name / "traces").glob("*.csv"))) == 2  # 1 controller x 1 scenario x 2 seeds
        assert read_summary(out / name)[0]["gait"] == name
    doc = read_aggregate(out)
    png = plot_over_gaits(
        doc["groups"],
        doc["over_gaits"],
        ["nearest-level"],
        doc["settings"]["gait_names"],
        "nominal",
        out.parent / "gaits.png",
    )
    assert png.stat().st_size > 10_000


def test_over_gaits_is_the_mean_of_the_per_gait_means(two_gaits):
    out, _, slow = two_gaits
    records = read_summary(out)
    assert len(records) == 4
    by_gait: dict[str, list[float]] = {}
    for r in records:
        by_gait.setdefault(r["gait"], []).append(r["metrics"]["e_pos_rms_deg"])
    assert set(by_gait) == {"opensim_subject01", slow.stem}
    # the slower gait has 1.2x the steps
    steps = {r["gait"]: r["n_steps"] for r in records}
    assert steps[slow.stem] == pytest.approx(1.2 * steps["opensim_subject01"], abs=1)
    per_gait_means = [sum(v) / len(v) for v in by_gait.values()]
    doc = read_aggregate(out)
    pooled = {(g["controller"], g["scenario"]): g for g in doc["over_gaits"]}[("nearest-level", "nominal")]
    assert pooled["mean"]["e_pos_rms_deg"] == pytest.approx(sum(per_gait_means) / 2, rel=1e-12)
    assert pooled["worst"]["e_pos_rms_deg"] == pytest.approx(max(max(v) for v in by_gait.values()), rel=1e-12)
    d = per_gait_means[0] - per_gait_means[1]
    assert pooled["std"]["e_pos_rms_deg"] == pytest.approx(abs(d) / np.sqrt(2), rel=1e-9)  # sample std of two
    assert pooled["n_runs"] == 4 and pooled["n_gaits"] == 2
    md = (out / "summary.md").read_text()
    assert md.startswith("# Controller comparison over 2 gaits")
    assert f"## Gait `{slow.stem}`" in md and "## Over gaits" in md
    # each gait's own contact model, named
    assert "`opensim_subject01`: configs/contact/opensim_subject01.yaml" in md
    assert f"`{slow.stem}`: opensim_subject01 (sidecar 'contact_params')" in md
    assert f"{pooled['mean']['e_pos_rms_deg']:.2f}" in md.split("## Over gaits")[1]
    csv = (out / "summary.csv").read_text().splitlines()
    assert csv[0].startswith("gait,table,") and any(line.startswith(OVER_GAITS + ",") for line in csv)


def test_one_gait_keeps_the_single_gait_layout(tmp_path):
    res = run_compare_gaits(
        tmp_path / "one",
        ["opensim_subject01"],
        figures=False,
        **{**SETTINGS, "seeds": 1, "jobs": 1, "scenarios": ["no-grf"]},
    )
    assert (res.out / "traces").is_dir() and not (res.out / "opensim_subject01").exists()
    assert (res.out / "summary.md").read_text().startswith("# Controller comparison\n")


def test_gait_lists_and_contact_models_are_checked(tmp_path):
    every = expand_gaits(["all"])
    assert "opensim_subject01" in every
    train, validation, test = expand_gaits(["train"]), expand_gaits(["validation"]), expand_gaits(["test"])
    assert sorted(train + validation + test) == sorted(every)
    assert not (set(train) & set(test) or set(validation) & set(train + test))
    with pytest.raises(ValueError, match="several gaits named"):
        expand_gaits(["opensim_subject01", "x/opensim_subject01.csv"])
    bare = gv.write(gv.time_scaled(0.85), tmp_path)  # no contact model of its own
    with pytest.raises(ValueError, match="contact_params"):
        run_compare_gaits(tmp_path / "c", ["opensim_subject01", str(bare)], **SETTINGS)
    with pytest.raises(ValueError, match="one contact model per gait"):
        run_compare_gaits(tmp_path / "c", ["opensim_subject01", str(bare)], contact=["opensim_subject01"], **SETTINGS)
    assert over_gaits([]) == []


def test_cli_compare_gaits(tmp_path, capsys):
    from exo_harness.cli import main

    slow = gv.write(gv.time_scaled(1.2), tmp_path, meta={"contact_params": "opensim_subject01"})
    argv = [
        "compare",
        "--controllers",
        "nearest-level",
        "--scenarios",
        "no-grf",
        "--seeds",
        "1",
        "--jobs",
        "2",
        "--no-figures",
        "--gaits",
        "opensim_subject01",
        str(slow),
        "--out",
        str(tmp_path / "o"),
    ]
    assert main(argv) == 0
    assert "per gait and over gaits" in capsys.readouterr().out
    assert (tmp_path / "o" / slow.stem / "summary.md").is_file()
    assert main(["compare", "--gaits", "no_such_gait", "--out", str(tmp_path / "p")]) == 2
    assert "no_such_gait" in capsys.readouterr().err


def test_cli_compare_gaits_draws_per_gait_figures_only_when_asked(tmp_path, capsys, monkeypatch):
    """The over-gaits figure by default; each gait's figures (seconds per gait) with --gait-figures."""
    from exo_harness import cli, compare

    slow = gv.write(gv.time_scaled(1.2), tmp_path, meta={"contact_params": "opensim_subject01"})
    argv = ["compare", "--controllers", "nearest-level", "--scenarios", "no-grf", "--seeds", "1", "--jobs", "1"]
    argv += ["--gaits", "opensim_subject01", str(slow)]
    drawn = []  # the per-gait figure directories asked for (drawing them is tested with one gait)
    monkeypatch.setattr(compare, "write_figures", lambda fig_dir, *a, **k: drawn.append(fig_dir.parent.name))
    assert cli.main(argv + ["--out", str(tmp_path / "default")]) == 0
    assert "(no figures: --gait-figures)" in capsys.readouterr().out
    assert (tmp_path / "default" / "figures" / "compare__gaits__no-grf.png").is_file() and drawn == []
    assert cli.main(argv + ["--gait-figures", "--out", str(tmp_path / "all")]) == 0
    assert "(with its figures)" in capsys.readouterr().out
    assert drawn == ["opensim_subject01", slow.stem]
    assert cli.main(["compare", "--gait-figures", "--out", str(tmp_path / "one")]) == 2
    assert "--gait-figures is for a comparison on several gaits" in capsys.readouterr().err
