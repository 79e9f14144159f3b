"""Build the shipped gait library's Schreiber & Moissenet (2019) cycles with ``exo gait import``.

``python -m tools.gait.build_library RAW_DIR [--print]``: RAW_DIR holds the trials' ``.c3d``
files (names as in the dataset, e.g. ``2014001_C4_05.c3d``); ``--print`` only prints the
``exo gait import`` commands (they are listed in ``data/gait/README.md``). Sources of the raw
files: the dataset's figshare record (doi:10.6084/m9.figshare.7734767, one archive per
participant) or the copy in github.com/aaronsfox/zmp-opensim under
``datasets/SchreiberMoissenet2019/data/<participant>/dynamic/``.

The very slow cycles (condition C1, 0-0.4 m/s: both legs of trial ``2014001_C1_01``) come from the
one C1 trial published outside the figshare archives: the copy in github.com/AnyBody/ammr
(``Application/MocapExamples/ADL_Gait_[beta]/C3DFiles/2014001/2014001_C1_01.c3d``, 791 504 bytes,
with the dataset's CC BY 4.0 licence file beside it). Trimmed copies of all these trials are
shipped in :data:`SHIPPED_RAW_DIR` (``data/schreiber-moissenet-2019/``, its README gives source,
licence and changes; a valid RAW_DIR): the reproduction test of ``tests/test_gait_library.py``
re-imports every cycle from them, or from the folder named by ``EXO_GAIT_RAW_DIR``.
``--trim-to`` writes such trimmed copies of ``REPRODUCED_RAW`` (the trials of the cycles that test
reproduces, all of them: only the markers the importer reads and the force-plate channels, every
frame); ``--skip-existing`` rebuilds only the cycles whose CSV is missing.

Subjects, sex and mass are the dataset's (the c3d SUBJECT group and its anthropometrics table);
the split is by subject: two subjects (a man and a woman) are held out for testing, four (two men,
two women) for validation.
"""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from exo_env.paths import DATA_DIR

# The shipped trimmed copies of the raw trials (REPRODUCED_RAW, written by --trim-to)
SHIPPED_RAW_DIR = DATA_DIR / "schreiber-moissenet-2019"

# participant, sex, height m, trials (self-selected C4, fast C5), split
SUBJECTS = (
    ("2014001", "M", 1.66, ("C4_05", "C5_01"), "train"),
    ("2014007", "F", 1.69, ("C4_04", "C5_04"), "train"),
    ("2014022", "F", 1.71, ("C4_04", "C5_02"), "train"),
    ("2014029", "M", 1.89, ("C4_05", "C5_05"), "train"),
    ("2014004", "M", 1.77, ("C4_02", "C5_01"), "test"),
    ("2014015", "F", 1.58, ("C4_04", "C5_03"), "test"),
    # validation (docs/PROTOCOL.md): participants no shipped controller was trained or tuned on
    ("2014031", "M", 1.77, ("C4_02", "C5_05"), "validation"),
    ("2015043", "M", 1.78, ("C5_05",), "validation"),
    ("2014050", "F", 1.64, ("C4_04", "C5_05"), "validation"),
    ("2015007", "F", 1.66, ("C4_03",), "validation"),
)
# Imported but not shipped (data/gait/README.md "The gait library"):
# - 2014014_C4_05 (M, 92 kg): the ankle of the leg's rigid chain dips in mid-swing to within
#   0.3 mm of its lowest stance height, so exo fit-grf finds no contact threshold between them;
# - 2014014_C5_04, 2014025_C4_04, 2014025_C5_02 (92 and 80.5 kg): the reference knee torque leaves
#   the actuator's force range by 10-20 N·m (tests/test_transmission.py's design check).
# Very slow walks: (participant, trial, side). One C1 trial yields a cycle of each leg (its strides
# last 2.5 s; the right cycle's stance is on the first plate, the left one's on the second).
SLOW_TRIALS = (("2014001", "C1_01", "right"), ("2014001", "C1_01", "left"))
# Every cycle's contact model is exo gait import's fit, exo fit-grf's with its default options
# (docs/MODEL.md §5.3): no per-cycle fit options.
CONDITIONS = {"C1": "very slow", "C4": "self-selected", "C5": "fast"}
CITATION = (
    "Schreiber C, Moissenet F (2019). A multimodal dataset of human gait at different walking speeds "
    "established on injury-free adult participants. Scientific Data 6:111. doi:10.1038/s41597-019-0124-4. "
    "Data: doi:10.6084/m9.figshare.7734767"
)
LICENSE = (
    "CC BY 4.0 (https://creativecommons.org/licenses/by/4.0/), the licence of the dataset's figshare record "
    "(doi:10.6084/m9.figshare.7734767). Credit: C. Schreiber and F. Moissenet, Rehazenter (Luxembourg). "
    "Processed (one periodic right-leg cycle, filtered, resampled) for this project."
)


def _command(raw_dir: str, subject: str, trial: str, side: str = "right") -> list[str]:
    sex, height, split = next((sx, h, sp) for s, sx, h, _, sp in SUBJECTS if s == subject)
    cond = trial[:2]
    name = f"sm2019_{subject}_{cond.lower()}" + ("" if side == "right" else f"_{side}")
    c3d = str(Path(raw_dir) / f"{subject}_{trial}.c3d")
    leg = "" if side == "right" else f", {side} leg"
    source = (
        f"Schreiber & Moissenet 2019 multi-speed gait dataset, participant {subject}, trial {trial} "
        f"({CONDITIONS[cond]} speed{leg}), overground walkway with two force plates; file {subject}_{trial}.c3d"
    )
    cmd = ["exo", "gait", "import", "--c3d", c3d, "--name", name, "--out-dir", "data/gait"]
    if side != "right":
        cmd += ["--side", side]
    return (
        cmd
        + ["--source", source, "--license", LICENSE]
        + ["--meta", f"subject=SM2019-{subject}", "--meta", f"sex={sex}", "--meta", f"height_m={height}"]
        + ["--meta", f"speed_condition={cond} {CONDITIONS[cond]}", "--meta", f"split={split}"]
        + ["--meta", f"citation={CITATION}", "--meta", "source_short=Schreiber & Moissenet 2019"]
        + ["--meta", "license_short=CC BY 4.0"]
    )


def commands(raw_dir: str) -> list[list[str]]:
    """The ``exo gait import`` commands of every Schreiber & Moissenet cycle (the self-selected and
    fast walks of each subject, then the very slow walks)."""
    out = [_command(raw_dir, subject, trial) for subject, _, _, trials, _ in SUBJECTS for trial in trials]
    return out + [_command(raw_dir, subject, trial, side) for subject, trial, side in SLOW_TRIALS]


# Markers the importer reads (Harrington hip, epicondyles, malleoli, metatarsal heads, heel).
IMPORT_MARKERS = ("L_IAS", "L_IPS", "R_IPS", "R_IAS", "R_FLE", "R_FME", "R_FAL", "R_TAM", "R_FCC", "R_FM1", "R_FM5")
# ... and of the left leg, for the left-leg cycle of the very slow trial.
IMPORT_MARKERS_BOTH = IMPORT_MARKERS + ("L_FLE", "L_FME", "L_FAL", "L_TAM", "L_FCC", "L_FM1", "L_FM5")
# The raw trials of the cycles the reproduction test re-imports (tests/test_gait_library.py, from
# SHIPPED_RAW_DIR or EXO_GAIT_RAW_DIR: every cycle built here), and the markers a trimmed copy
# (--trim-to, as shipped) keeps.
REPRODUCED_RAW = {
    **{f"{subject}_{trial}": IMPORT_MARKERS for subject, _, _, trials, _ in SUBJECTS for trial in trials},
    **{f"{subject}_{trial}": IMPORT_MARKERS_BOTH for subject, trial, _ in SLOW_TRIALS},
}


def trim_c3d(src: str | Path, dst: str | Path, markers: tuple[str, ...] = IMPORT_MARKERS) -> Path:
    """A copy of the c3d ``src`` with only ``markers`` and the force-plate channels (the EMG
    channels and the other markers dropped; parameters, events and subject data kept); the
    markers and the plates' forces and centres of pressure are checked to be unchanged."""
    import ezc3d
    import numpy as np

    c3d = ezc3d.c3d(str(src))
    p = c3d["parameters"]
    labels = list(p["POINT"]["LABELS"]["value"])
    keep = [labels.index(m) for m in markers]
    c3d["data"]["points"] = c3d["data"]["points"][:, keep, :]
    p["POINT"]["LABELS"]["value"] = list(markers)
    p["POINT"]["DESCRIPTIONS"]["value"] = [p["POINT"]["DESCRIPTIONS"]["value"][i] for i in keep]
    del c3d["data"]["meta_points"]  # rebuilt by ezc3d for the kept markers
    channels = p["FORCE_PLATFORM"]["CHANNEL"]["value"]
    analog = sorted({int(v) - 1 for v in np.ravel(channels)})
    c3d["data"]["analogs"] = c3d["data"]["analogs"][:, analog, :]
    for key in ("LABELS", "DESCRIPTIONS", "UNITS", "GAIN", "SCALE", "OFFSET"):
        value = p["ANALOG"][key]["value"]
        p["ANALOG"][key]["value"] = (
            np.asarray(value)[analog] if isinstance(value, np.ndarray) else [value[i] for i in analog]
        )
    new_index = {a + 1: i + 1 for i, a in enumerate(analog)}
    p["FORCE_PLATFORM"]["CHANNEL"]["value"] = np.vectorize(lambda v: new_index[int(v)])(channels).astype(int)
    c3d.write(str(dst))
    a = ezc3d.c3d(str(src), extract_forceplat_data=True)
    b = ezc3d.c3d(str(dst), extract_forceplat_data=True)
    same = np.array_equal(a["data"]["points"][:, keep], b["data"]["points"], equal_nan=True)
    for pa, pb in zip(a["data"]["platform"], b["data"]["platform"], strict=True):
        same &= np.array_equal(pa["force"], pb["force"])
        same &= np.array_equal(pa["center_of_pressure"], pb["center_of_pressure"], equal_nan=True)
    if not same:
        raise RuntimeError(f"{dst}: the trimmed copy of {src} differs in its markers or forces")
    return Path(dst)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.gait.build_library", description=__doc__.split("\n")[0])
    parser.add_argument("raw_dir", help="folder with the trials' .c3d files")
    parser.add_argument("--print", action="store_true", help="print the commands only")
    parser.add_argument("--skip-existing", action="store_true", help="skip cycles whose CSV exists in data/gait")
    parser.add_argument(
        "--trim-to", default=None, help=f"only write trimmed copies of {', '.join(REPRODUCED_RAW)} into this folder"
    )
    args = parser.parse_args(argv)
    if args.trim_to:
        Path(args.trim_to).mkdir(parents=True, exist_ok=True)
        for trial, markers in REPRODUCED_RAW.items():
            print(trim_c3d(Path(args.raw_dir) / f"{trial}.c3d", Path(args.trim_to) / f"{trial}.c3d", markers))
        return 0
    from exo_env.gait import importer

    def run_import(argv: list[str]) -> int:  # `exo gait import ARGV`, without the harness's CLI
        p = argparse.ArgumentParser(prog="exo gait import")
        importer.add_arguments(p)
        return importer.run(p.parse_args(argv))

    for cmd in commands(args.raw_dir):
        out = Path(cmd[cmd.index("--out-dir") + 1]) / (cmd[cmd.index("--name") + 1] + ".csv")
        if args.skip_existing and out.is_file():
            continue
        print(shlex.join(cmd), flush=True)
        if not args.print:
            code = run_import(cmd[3:])
            if code:
                return code
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
