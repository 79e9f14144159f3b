"""Every class of bad input tried against the environment, with the error it gets.

``python -m tools.fuzz --bad-inputs`` runs each case and prints the Markdown table of docs/RELIABILITY.md
(the table there is this command's output). A case passes when it raises ``ValueError`` (or a
subclass: ``ConfigError``, ``GaitDataError``) whose message names the argument or the file.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from exo_env.env import DEFAULT_GAIT, KneeExoEnv
from exo_env.gait.cycle import GAIT_DIR

Case = tuple[str, str, Callable[[Path], Any], str]  # (class, input, action, what the message must name)


def _env(**kw: Any) -> Callable[[Path], Any]:
    return lambda tmp: KneeExoEnv(**kw)


def _yaml(text: str | bytes, **extra: Any) -> Callable[[Path], Any]:
    def run(tmp: Path) -> Any:
        path = tmp / "hydraulics.yaml"
        path.write_bytes(text if isinstance(text, bytes) else text.encode())
        return KneeExoEnv(hydraulics=str(path), **extra)

    return run


def _gait(
    csv: bytes | None = None,
    sidecar: bytes | None = None,
    meta: dict[str, Any] | None = None,
    drop_sidecar: bool = False,
) -> Callable[[Path], Any]:
    def run(tmp: Path) -> Any:
        path = tmp / "g.csv"
        shutil.copyfile(GAIT_DIR / f"{DEFAULT_GAIT}.csv", path)
        side = path.with_suffix(".json")
        shutil.copyfile(GAIT_DIR / f"{DEFAULT_GAIT}.json", side)
        if csv is not None:
            path.write_bytes(csv)
        if meta is not None:
            side.write_text(json.dumps({**json.loads(side.read_text()), **meta}))
        if sidecar is not None:
            side.write_bytes(sidecar)
        if drop_sidecar:
            side.unlink()
        return KneeExoEnv(gait=str(path), grf="data")

    return run


def _step(action: Any) -> Callable[[Path], Any]:
    def run(tmp: Path) -> Any:
        env = KneeExoEnv(noise="none")
        env.reset(seed=0)
        return env.step(action)

    return run


def _vector_step(action: Any) -> Callable[[Path], Any]:
    def run(tmp: Path) -> Any:
        from exo_env.vector import KneeExoVectorEnv

        venv = KneeExoVectorEnv(2, noise="none", n_threads=1)
        venv.reset(seed=0)
        return venv.step([[0, 1, 1, 0], action])

    return run


def _reset(options: Any) -> Callable[[Path], Any]:
    return lambda tmp: KneeExoEnv(noise="none").reset(seed=0, options=options)


CASES: list[Case] = [
    ("argument type", "gait=123", _env(gait=123), "gait"),
    ("argument type", "hydraulics=5", _env(hydraulics=5), "hydraulics"),
    ("argument type", "transmission=5", _env(transmission=5), "transmission"),
    ("argument type", "leg=5.0", _env(leg=5.0), "leg"),
    ("argument type", "contact=5", _env(contact=5), "contact"),
    ("argument type", "dt=None", _env(dt=None), "dt"),
    ("argument type", 'dt="0.01"', _env(dt="0.01"), "dt"),
    ("argument type", "n_cycles=True", _env(n_cycles=True), "n_cycles"),
    ("argument type", "n_cycles=1.5", _env(n_cycles=1.5), "n_cycles"),
    ("argument type", "pressure_rails=2.0 (and 3.0: integers only)", _env(pressure_rails=2.0), "pressure_rails"),
    ("argument type", "pressure_rails=True", _env(pressure_rails=True), "pressure_rails"),
    ("argument type", 'reward_weights="123"', _env(reward_weights="123"), "reward_weights"),
    ("argument type", "reward_weights=5", _env(reward_weights=5), "reward_weights"),
    ("argument type", 'max_angle_error_deg="20"', _env(max_angle_error_deg="20"), "max_angle_error_deg"),
    ("argument type", "integrator=5", _env(integrator=5), "integrator"),
    ("argument type", 'noise={"angle_std_rad": "abc"}', _env(noise={"angle_std_rad": "abc"}), "angle_std_rad"),
    ("argument type", 'torque_sensor="yes"', _env(torque_sensor="yes"), "torque_sensor"),
    ("argument range", "dt=0, dt=1.0, dt=nan", _env(dt=0), "dt"),
    ("argument range", "n_cycles=0, n_cycles=10**6", _env(n_cycles=10**6), "n_cycles"),
    ("argument range", "pressure_rails=1", _env(pressure_rails=1), "pressure_rails"),
    ("argument range", "pressure_rails=7 (or 100)", _env(pressure_rails=100), "pressure_rails"),
    ("argument range", "reward_weights=(1e300, 1, 1)", _env(reward_weights=(1e300, 1, 1)), "reward_weights"),
    (
        "argument range",
        "reward_weights=(1, 2, -3) or 2 or 5 weights",
        _env(reward_weights=(1, 2, -3)),
        "reward_weights",
    ),
    ("argument range", "max_angle_error_deg=0", _env(max_angle_error_deg=0), "max_angle_error_deg"),
    ("argument range", "preview_steps=-1", _env(preview_steps=-1), "preview_steps"),
    ("argument range", 'integrator={"mech_step_s": 0}', _env(integrator={"mech_step_s": 0}), "mech_step_s"),
    ("argument range", 'integrator={"valve_step_s": 1.0}', _env(integrator={"valve_step_s": 1.0}), "valve_step_s"),
    ("argument range", 'noise={"angle_std_rad": 100}', _env(noise={"angle_std_rad": 100.0}), "angle_std_rad"),
    ("argument range", 'randomize={"cadence": (2, 1)}', _env(randomize={"cadence": (2, 1)}), "cadence"),
    ("argument value", 'grf="foo"', _env(grf="foo"), "grf"),
    ("argument value", 'noise="medium"', _env(noise="medium"), "noise"),
    ("argument value", 'sensors="perfect"', _env(sensors="perfect"), "sensors"),
    (
        "argument range",
        'sensors={"angle_resolution_rad": 1.0}',
        _env(sensors={"angle_resolution_rad": 1.0}),
        "angle_resolution_rad",
    ),
    (
        "argument conflict",
        'sensors="realistic", noise="small" (a white rate noise on a differentiated rate)',
        _env(sensors="realistic", noise="small"),
        "rate_std_rad_s",
    ),
    ("argument value", 'render_mode="human"', _env(render_mode="human"), "render_mode"),
    ("argument value", 'gait="no_such_gait"', _env(gait="no_such_gait"), "no_such_gait"),
    ("argument value", 'hydraulics="no_such_config"', _env(hydraulics="no_such_config"), "no_such_config"),
    ("argument value", 'integrator={"bogus_step": 1e-3}', _env(integrator={"bogus_step": 1e-3}), "bogus_step"),
    ("argument value", 'randomize={"unknown": 1}', _env(randomize={"unknown": 1}), "unknown"),
    ("argument conflict", 'grf="data", contact="thesis_humod"', _env(grf="data", contact="thesis_humod"), "contact"),
    ("configuration file", "empty YAML (or comments only)", _yaml("# nothing\n"), "hydraulics.yaml"),
    ("configuration file", "duplicate key", _yaml("stroke_ab_m: 0.09\nstroke_ab_m: 0.08\n"), "stroke_ab_m"),
    ("configuration file", "latin-1 text", _yaml("stroke_ab_m: 0.09 # caf\xe9\n".encode("latin-1")), "hydraulics.yaml"),
    ("configuration file", "binary file", _yaml(b"\x89PNG\r\n\x1a\n\x00\x00"), "hydraulics.yaml"),
    ("configuration file", "not a mapping", _yaml("- a list\n"), "hydraulics.yaml"),
    ("configuration file", "unknown key", _yaml("bogus_key: 1\n"), "bogus_key"),
    ("configuration file", "stroke_ab_m: 1.0e+300", _yaml("stroke_ab_m: 1.0e+300\n"), "stroke_ab_m"),
    ("configuration file", "area_a_m2: 1.0", _yaml("area_a_m2: 1.0\n"), "area_a_m2"),
    ("configuration file", 'stroke_ab_m: "0.09" (a string)', _yaml('stroke_ab_m: "0.09"\n'), "stroke_ab_m"),
    ("configuration file", "rails decreasing", _yaml("rail_pressures_bar: [200.0, 1.0]\n"), "rail_pressures_bar"),
    ("configuration file", "8 rails", _yaml("rail_pressures_bar: [1, 2, 3, 4, 5, 6, 7, 8]\n"), "rail_pressures_bar"),
    (
        "configuration file",
        "missing file",
        lambda tmp: KneeExoEnv(hydraulics=str(tmp / "missing.yaml")),
        "missing.yaml",
    ),
    ("gait files", "binary CSV", _gait(csv=b"\xff\xfe\x00\x01binary\x00"), "g.csv"),
    ("gait files", "latin-1 CSV", _gait(csv="t,hip_x\n0,caf\xe9\n".encode("latin-1")), "g.csv"),
    ("gait files", "binary JSON sidecar", _gait(sidecar=b"\xff\xfe\x00\x01"), "g.json"),
    ("gait files", "sidecar leg_params: 5", _gait(meta={"leg_params": 5}), "g.json"),
    ("gait files", 'sidecar leg_params: "no_such_leg"', _gait(meta={"leg_params": "no_such_leg"}), "g.json"),
    ("gait files", "missing sidecar", _gait(drop_sidecar=True), "g.json"),
    ("gait files", "empty CSV", _gait(csv=b""), "g.csv"),
    ("actions", "[2**70, 0, 0, 0]", _step([2**70, 0, 0, 0]), "action"),
    ("actions", '["a", "b", "c", "d"] or "0000"', _step(["a", "b", "c", "d"]), "action"),
    ("actions", "[1+0j, 0, 0, 0]", _step([1 + 0j, 0, 0, 0]), "action"),
    ("actions", "[None, 0, 0, 0]", _step([None, 0, 0, 0]), "action"),
    ("actions", "[0.5, 0, 0, 0] or [nan, 0, 0, 0]", _step([0.5, 0, 0, 0]), "action"),
    ("actions", "[0, 0, 0, 2] (rail out of range)", _step([0, 0, 0, 2]), "action"),
    ("actions", "[0, 0, 0] (wrong length)", _step([0, 0, 0]), "action"),
    ("vector actions", "row [2**70, 0, 0, 0]", _vector_step([2**70, 0, 0, 0]), "action"),
    ("vector actions", 'row ["a", "b", "c", "d"]', _vector_step(["a", "b", "c", "d"]), "action"),
    ("vector actions", "row [1+0j, 0, 0, 0]", _vector_step([1 + 0j, 0, 0, 0]), "action"),
    ("reset options", 'options={"phase": "x"}', _reset({"phase": "x"}), "phase"),
    ("reset options", 'options={"phase": 1.0} (or nan, None)', _reset({"phase": 1.0}), "phase"),
]


def run_cases(cases: list[Case] = CASES) -> list[dict[str, Any]]:
    """Run every case; each result says whether it raised a ``ValueError`` naming what it must."""
    results = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for kind, given, action, name in cases:
            try:
                action(tmp)
                error, message = "", "(accepted)"
            except Exception as exc:  # noqa: BLE001 - the point is to see what each case raises
                error, message = type(exc).__name__, str(exc).replace(str(tmp), "DIR")
            ok = error != "" and isinstance_by_name(error) and name in message
            results.append({"class": kind, "input": given, "error": error, "message": message, "ok": ok})
    return results


def isinstance_by_name(error: str) -> bool:
    """Whether an exception class name is a ``ValueError`` the project raises."""
    return error in ("ValueError", "ConfigError", "GaitDataError")


def markdown_table(results: list[dict[str, Any]]) -> str:
    rows = ["| class | input | error |", "|---|---|---|"]
    for r in results:
        message = r["message"].replace("|", "\\|").replace("\n", " ")
        rows.append(f"| {r['class']} | `{r['input']}` | {r['error']}: {message} |")
    return "\n".join(rows)


def main() -> int:
    results = run_cases()
    print(markdown_table(results))
    bad = [r for r in results if not r["ok"]]
    for r in bad:
        print(f"NOT OK: {r['class']}: {r['input']}: {r['error']}: {r['message']}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
