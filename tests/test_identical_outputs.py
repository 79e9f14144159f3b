"""The refactoring check (tools/identical_outputs.py): what it ignores and what it reports."""

from __future__ import annotations

import copy

from tools.identical_outputs import differences, reduced


def _run(controller: str, seed: int, e: float) -> dict:
    return {
        "controller": controller,
        "scenario": "nominal",
        "gait": "g",
        "seed": seed,
        "metrics": {"e_pos_rms_deg": e, "decision_time_us_median": 5.0 + seed, "decision_cpu_us_max": 9.0},
        "wall_time_s": 0.1 * seed,
        "config": {"label": ""},
    }


def test_timing_fields_and_run_order_do_not_count() -> None:
    a = [_run("b", 1, 0.5), _run("a", 0, 0.4), _run("a", 10, 0.3)]
    b = copy.deepcopy(a[::-1])
    for r in b:
        r["wall_time_s"] += 3.0
        r["metrics"]["decision_time_us_median"] *= 2
    ra, rb = reduced(a), reduced(b)
    assert ra == rb
    assert [(r["controller"], r["seed"]) for r in ra] == [("a", 0), ("a", 10), ("b", 1)]  # seeds numerically
    assert "wall_time_s" not in ra[0] and set(ra[0]["metrics"]) == {"e_pos_rms_deg"}
    assert differences({"knee-exo": ra}, {"knee-exo": rb}) == []


def test_a_changed_number_and_a_missing_run_are_named() -> None:
    ref = {"knee-exo": reduced([_run("a", 0, 0.4), _run("a", 1, 0.5)])}
    changed = copy.deepcopy(ref)
    changed["knee-exo"][1]["metrics"]["e_pos_rms_deg"] = 0.5 + 1e-15  # a reordered sum
    (line,) = differences(ref, changed)
    assert "a/nominal/g/seed 1" in line and "e_pos_rms_deg" in line
    fewer = {"knee-exo": ref["knee-exo"][:1]}
    assert differences(ref, fewer) == [
        ".knee-exo: 2 entries in the reference, 1 now",
        ".knee-exo[a/nominal/g/seed 1]: only in the reference outputs",
    ]
    more = {"knee-exo": reduced([_run("0-new", 0, 1.0), *ref["knee-exo"]])}  # sorted first
    assert differences(ref, more)[1:] == [".knee-exo[0-new/nominal/g/seed 0]: only in the current outputs"]
    typed = copy.deepcopy(ref)
    typed["knee-exo"][0]["seed"] = 0.0  # the same value, another type
    assert differences(ref, typed)


def test_the_tables_are_compared_without_their_timings(tmp_path) -> None:
    from tools.identical_outputs import tables

    def write(d, t_median, wall, e):
        d.mkdir()
        (d / "summary.md").write_text(
            f"# Controller comparison\n\nCommand: `exo compare --out {d}` ({wall} s).\n"
            f"| e_φ2,rms | ° | {e} |\n| t_decision, median | µs | {t_median} |\n"
        )
        (d / "summary.csv").write_text(
            "table,side,scenario,metric,parameter,unit,a__mean\n"
            f"T,,nominal,e_pos_rms_deg,e,°,{e}\nT,,nominal,decision_time_us_median,t,µs,{t_median}\n"
        )
        return tables(d)

    a = write(tmp_path / "a", 5.1, 12, 0.40)
    b = write(tmp_path / "b", 9.9, 30, 0.40)  # other timings, another directory
    assert a == b and a["summary.md"][2] == "Command: (masked)"
    assert differences({"knee-exo:tables": a}, {"knee-exo:tables": b}) == []
    c = write(tmp_path / "c", 5.1, 12, 0.41)
    diff = differences({"knee-exo:tables": a}, {"knee-exo:tables": c})
    assert len(diff) == 2 and all("0.41" in line for line in diff)  # one line of each table
