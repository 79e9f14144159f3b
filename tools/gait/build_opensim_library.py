"""Build the gait library's cycles of the OpenSim Gait10dof18musc example trial with ``exo gait import``.

``python -m tools.gait.build_opensim_library [--print] [--no-fit]``: imports the left-leg cycle
``opensim_subject01_left`` from the shipped ``data/opensim-gait10dof18musc/subject01_walk.trc``
(markers) and ``subject01_walk_grf.mot`` (the two belts' forces) into ``data/gait`` (``--print``
only prints the command, which ``data/gait/README.md`` lists).

The walking trial tracks thigh and shank marker clusters but not the femoral epicondyles or
malleoli (those were in the static trial), so the knee and ankle markers are placed from the
scaled model ``subject01.osim``'s marker set (``--osim``, :mod:`exo_env.gait.virtual_markers`);
the pelvis has both ASIS and one sacral marker, the mid-PSIS point of the Harrington regression.
The right leg's cycle of this trial is ``opensim_subject01`` (``exo_env.gait.build_default``, from
the inverse kinematics); the next left stride runs past the end of the 2.5 s recording, so the
trial gives one left cycle. Subject, licence and split are those of ``opensim_subject01``.
"""

from __future__ import annotations

import argparse
import shlex

from exo_env.gait.build_default import LIBRARY_META, LICENSE
from exo_env.paths import DATA_DIR

TRIAL_DIR = DATA_DIR / "opensim-gait10dof18musc"
SUBJECT_MASS_KG = 72.6  # subject01.osim's total mass, that of opensim_subject01
SOURCE = (
    "OpenSim Gait10dof18musc example walking trial 'subject01_walk' (opensim-org/opensim-models, "
    "Pipelines/Gait10dof18musc), left leg: markers subject01_walk.trc, forces subject01_walk_grf.mot "
    "(split-belt instrumented treadmill); knee and ankle markers placed from the scaled model subject01.osim"
)


def command(side: str = "left", trial_dir: str | None = None, out_dir: str = "data/gait") -> list[str]:
    """The ``exo gait import`` command of the trial's ``side`` leg (``trial_dir``: the folder of
    the OpenSim files, default the shipped one)."""
    d = str(trial_dir or TRIAL_DIR.relative_to(DATA_DIR.parent))
    s = side[0].upper()
    cmd = ["exo", "gait", "import", "--trc", f"{d}/subject01_walk.trc", "--mot", f"{d}/subject01_walk_grf.mot"]
    cmd += ["--osim", f"{d}/subject01.osim", "--mass", f"{SUBJECT_MASS_KG:g}", "--side", side]
    cmd += ["--name", f"opensim_subject01_{side}", "--out-dir", out_dir]
    cmd += ["--marker", "psis_r=V.Sacral", "--marker", "psis_l=V.Sacral"]
    cmd += ["--marker", f"knee={s}.Knee.Lat,{s}.Knee.Med", "--marker", f"ankle={s}.Ankle.Lat,{s}.Ankle.Med"]
    cmd += ["--marker", f"toe={s}.Toe.Lat,{s}.Toe.Med", "--marker", f"heel={s}.Heel"]
    # the knee centre follows the shank (tibia) cluster, not the thigh's: with the femur-fixed
    # epicondyles the knee-malleoli distance varies by 29 mm over the cycle (thigh soft-tissue
    # artefact and the knee's roll-and-glide), which the plant's rigid shank turns into ankle
    # height errors of up to 16 mm: a late-swing dip that caps the contact threshold and a heel
    # that seems to leave the ground in mid-stance (the vertical force fitted to 60 % error)
    cmd += ["--osim-body", f"{s}.Knee.Lat=tibia_{side[0]}", "--osim-body", f"{s}.Knee.Med=tibia_{side[0]}"]
    cmd += ["--source", SOURCE, "--license", LICENSE]
    for key, value in LIBRARY_META.items():
        if key != "contact_fit":  # opensim_subject01's own fit; the import fits this cycle's
            cmd += ["--meta", f"{key}={value}"]
    return cmd


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tools.gait.build_opensim_library", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--print", action="store_true", help="print the command only")
    parser.add_argument("--no-fit", action="store_true", help="skip the contact fit")
    args = parser.parse_args(argv)
    from exo_env.gait import importer

    cmd = command()
    print(shlex.join(cmd), flush=True)
    if args.print:
        return 0
    p = argparse.ArgumentParser(prog="exo gait import")
    importer.add_arguments(p)
    return importer.run(p.parse_args(cmd[3:] + (["--no-fit"] if args.no_fit else [])))


if __name__ == "__main__":
    raise SystemExit(main())
