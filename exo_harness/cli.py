"""The ``exo`` command line."""

from __future__ import annotations

import argparse
import dataclasses
import os
import signal
import sys
import textwrap
from collections.abc import Callable, Sequence
from pathlib import Path

from exo_harness import cli_eval


def _cmd_simulate(args: argparse.Namespace) -> int:
    from exo_env.outdir import check_output_dir
    from exo_harness.simulate import simulate_to_dir

    check_output_dir(Path(args.out), args.overwrite)

    env_kwargs = {
        "gait": args.gait,
        "noise": args.noise,
        "grf": args.grf,
        "n_cycles": args.cycles,
        "torque_sensor": not args.no_torque_sensor,
    }
    print(
        f"simulating {args.cycles} gait cycle(s) of '{args.gait}' (noise {args.noise}, GRF {args.grf}) ...", flush=True
    )
    res = simulate_to_dir(args.out, env_kwargs, seed=args.seed, overwrite=args.overwrite)
    m = res.metrics
    print(f"  shank angle error  RMS {m['e_pos_rms_deg']:.3f} deg   max {m['max_abs_pos_err_deg']:.3f} deg")
    print(f"  shank rate error   RMS {m['e_vel_rms_rad_s']:.3f} rad/s")
    print(f"  GRF moment error   RMS {m['e_mgrf_rms_nm']:.2f} N·m")
    print(f"  supply energy E_in     {m['energy_in_j']:.2f} J")
    print(f"  force switches         {m['n_force_switches']}   valve switches A-D {m['valve_switches']}")
    if res.terminated_by:
        print(f"  episode terminated early: {res.terminated_by}")
    print(f"wrote {Path(args.out) / 'trace.csv'}, summary.json, run.png ({res.wall_time_s:.2f} s)")
    return 0


def _cmd_mpc_figure(args: argparse.Namespace) -> int:
    from exo_harness.mpc_figure import plot_predictions

    if args.rate_phase:
        return _rate_phase_figure(args)
    params = {"horizon": args.horizon} if args.horizon is not None else {}
    path = plot_predictions(args.out, scenario=args.scenario, seed=args.seed, every=args.every, **params)
    print(f"wrote {path}")
    return 0


def _rate_phase_figure(args: argparse.Namespace) -> int:
    import numpy as np

    from exo_harness.best_found import load_best_found
    from exo_harness.mpc_figure import plot_rate_by_phase, rate_error_by_phase

    best_found_commands = {}
    for item in args.best_found_point or []:
        file, _, index = item.rpartition(":")
        try:
            doc = load_best_found(file)
            point = doc["points"][int(index)]
        except (ValueError, IndexError) as exc:
            print(
                f"exo mpc-figure: --best-found-point {item!r}: {exc} (FILE:INDEX of best_found.json's points)",
                file=sys.stderr,
            )
            return 2
        m = point["metrics"]
        label = (
            f"best-found w_ė {point.get('rate_weight', 0.0):g} ({m['n_force_switches']} sw, "
            f"{m['energy_in_j']:.1f} J, {m['e_pos_rms_deg']:.3f}°)"
        )
        best_found_commands[label] = np.asarray(point["commands"], dtype=np.int64)
    result = rate_error_by_phase(
        scenario=args.scenario, seeds=tuple(range(args.seeds)), best_found_commands=best_found_commands
    )
    for name, r in result.items():
        bins = " ".join(f"{v:.3f}" for v in r["rate"])
        print(f"{name}: RMS {float(r['rms']):.3f} rad/s; per tenth of the cycle: {bins}")
        for key in ("prediction_error", "estimate_error"):
            if key in r:
                print(f"  {key.replace('_', ' ')}: " + " ".join(f"{v:.3f}" for v in r[key]))
    path = plot_rate_by_phase(args.out, result, args.scenario)
    print(f"wrote {path}")
    return 0


def _cmd_fit_grf(args: argparse.Namespace) -> int:
    from exo_env.outdir import check_output_file
    from exo_env.plant import contact_fit

    check_output_file(args.out)  # before the fit
    return contact_fit.run_fit(args)


def _cmd_fit_cgb(args: argparse.Namespace) -> int:
    from exo_env.med import identify

    argv = ["--gait", args.gait, "--criterion", args.criterion] + (["--out", args.out] if args.out else [])
    return identify.main(argv)


def _cmd_gait(args: argparse.Namespace) -> int:
    from exo_env.gait import GaitDataError, load_gait

    if args.action == "list":
        from exo_env.gait import library

        print(library.format_table(library.library_entries()))
        return 0
    if args.action == "import":
        from exo_env.gait import importer

        return importer.run(args)
    if args.action == "check":
        if not args.path:
            raise SystemExit("exo gait check: give the path of a gait CSV")
        from exo_env.params import ConfigError
        from exo_env.plant.leg_params import resolve_gait_leg  # numba-free: a check needs no compiler

        try:
            g = load_gait(args.path)
            _, leg_note = resolve_gait_leg(g)  # the sidecar's leg parameters, checked as the environment checks them
        except (GaitDataError, ConfigError) as exc:
            print(f"invalid: {exc}", file=sys.stderr)
            return 1
        ang = g.segment_angles()
        import numpy as np

        print(
            f"ok: {g.name}: {g.n_samples} samples at {1 / g.dt_s:.0f} Hz, period {g.period_s:.3f} s, "
            f"knee angle {np.degrees(ang['psi'].min()):.1f}–{np.degrees(ang['psi'].max()):.1f} deg; {leg_note}"
        )
        return 0
    if args.action == "build-default":
        from exo_env.gait import build_default

        return int(build_default.main() or 0)
    raise SystemExit(f"unknown gait action {args.action!r}")


def _cmd_train(args: argparse.Namespace) -> int:
    from exo_harness import trainers

    try:
        trainers.run(args.algo, args.config, args.out, resume=args.resume, quiet=args.quiet)
    except ValueError as exc:
        raise SystemExit(f"exo train {args.algo}: {exc}") from None
    return 0


def _cmd_describe(args: argparse.Namespace) -> int:
    from exo_env.env import KneeExoEnv

    env = KneeExoEnv(gait=args.gait, pressure_rails=args.rails)
    d = env.describe()
    print(f"gait {env.gait_cycle.name}: period {env.plant.gait.period_s:.3f} s, {env.n_steps} steps of {d.dt} s")
    print(f"action space {env.action_space}; observation ({len(d.observation_names)}):")
    print("  " + ", ".join(d.observation_names))
    print(f"{d.force_levels.n_levels} force levels [N]: " + " ".join(f"{f:.0f}" for f in d.force_levels.forces_n))
    print(f"{env.plant.n_force_classes} distinct forces (a force switch is a change between them)")
    return 0


def _add_simulate(s: argparse.ArgumentParser) -> None:
    s.add_argument("--gait", default="opensim_subject01", help="shipped gait name or path to a gait CSV")
    s.add_argument("--noise", default="small", choices=["none", "small", "large"])
    s.add_argument("--grf", default="model", choices=["model", "data", "none"])
    s.add_argument("--no-torque-sensor", action="store_true")
    s.add_argument("--cycles", type=int, default=1)
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--out", required=True, help="output directory (written beside it, then renamed onto it)")
    s.add_argument("--overwrite", action="store_true", help="replace a non-empty output directory")
    s.set_defaults(func=_cmd_simulate)


def _add_mpc_figure(m: argparse.ArgumentParser) -> None:
    m.add_argument("--scenario", default="nominal", help="harness scenario (default nominal)")
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--horizon", type=int, default=None, help="prediction horizon NH (default: the controller's)")
    m.add_argument("--every", type=int, default=5, help="draw every N-th decision's prediction")
    m.add_argument(
        "--rate-phase",
        action="store_true",
        help="instead: the RMS rate error per tenth of the gait cycle of mpc-long, mpc-brute and best-found points, "
        "with mpc-long's rate prediction and estimate errors",
    )
    m.add_argument("--seeds", type=int, default=1, help="--rate-phase: seeds 0..N-1 of the controllers' runs")
    m.add_argument(
        "--best-found-point",
        "--oracle-point",
        dest="best_found_point",
        nargs="*",
        metavar="FILE:INDEX",
        help="--rate-phase: best_found.json points to replay beside them (--oracle-point: its former name)",
    )
    m.add_argument("--out", required=True, help="PNG file to write")
    m.set_defaults(func=_cmd_mpc_figure)


def _add_fit_cgb(fc: argparse.ArgumentParser) -> None:
    fc.add_argument("--gait", default="opensim_subject01")
    fc.add_argument(
        "--criterion",
        default="angles",
        choices=["angles", "angles+landing"],
        help="Eq. 7 NRMSE of the angles (the thesis), or with the heel-strike time and z_hs added",
    )
    fc.add_argument("--out", default=None, help="write the fitted CGB parameters to this YAML file")
    fc.set_defaults(func=_cmd_fit_cgb)


def _add_fit_grf(f: argparse.ArgumentParser) -> None:
    from exo_env.plant.contact_fit import add_fit_arguments

    f.description = (
        "Identify the ground-contact (GRF) model constants from a gait cycle's measured "
        "GRF; reports e_MGRF and the vertical and fore-aft force errors as % of the data's rms."
    )
    add_fit_arguments(f)
    f.add_argument("--out", required=True, help="YAML file to write (e.g. configs/contact/NAME.yaml)")
    f.set_defaults(func=_cmd_fit_grf)


def _add_gait_check(gc: argparse.ArgumentParser) -> None:
    gc.add_argument("path", nargs="?")


def _add_gait_import(gi: argparse.ArgumentParser) -> None:
    from exo_env.gait.importer import add_arguments

    add_arguments(gi)


def _add_nothing(p: argparse.ArgumentParser) -> None:
    """A sub-command without options of its own."""


Adder = Callable[[argparse.ArgumentParser], None]


@dataclasses.dataclass(frozen=True)
class Nested:
    """A command with actions of its own (``exo gait ACTION``), whose options are built as lazily
    as the commands' (only the action named on the command line gets its options)."""

    add: Adder  # the command's own defaults
    dest: str  # the namespace attribute that names the action
    actions: dict[str, tuple[str, Adder]]


# exo gait ACTION: one-line help and what adds the action's options
GAIT_ACTIONS: dict[str, tuple[str, Adder]] = {
    "list": ("the shipped gait library with its train/test split", _add_nothing),
    "check": ("validate a gait CSV (and its sidecar's leg parameters)", _add_gait_check),
    "build-default": ("rebuild the default cycle from the shipped OpenSim trial", _add_nothing),
    "import": (
        "a checked gait cycle (+ scaled leg, fitted contact model) from a .c3d or .trc + .mot recording",
        _add_gait_import,
    ),
}


def _add_gait(g: argparse.ArgumentParser) -> None:
    g.set_defaults(func=_cmd_gait)


def _add_train(t: argparse.ArgumentParser) -> None:
    from exo_harness.trainers import trainers

    found = trainers()
    lines = ["Train a learned controller. The trainers (their registry: exo_harness.trainers):", ""]
    for e in found.values():
        text = f"{e.name}: {e.description}; default --config {e.default_config}" + (f". {e.note}" if e.note else "")
        lines += textwrap.wrap(text, 100, initial_indent="  ", subsequent_indent="      ", break_on_hyphens=False)
    t.description = "\n".join(lines)
    t.formatter_class = argparse.RawDescriptionHelpFormatter
    t.add_argument("algo", metavar="TRAINER", choices=list(found), help="one of: " + ", ".join(found))
    t.add_argument("--config", default=None, help="training configuration (YAML; default: the trainer's, above)")
    t.add_argument("--out", required=True, help="run directory (checkpoints, logs, final policy)")
    t.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --out from its latest checkpoint (trainers that can; ppo: only a checkpoint "
        "this user account wrote, its files matching their signed manifest)",
    )
    t.add_argument("--quiet", action="store_true", help="no progress output")
    t.set_defaults(func=_cmd_train)


def _cmd_compile(args: argparse.Namespace) -> int:
    from exo_harness.harness import default_jobs
    from exo_harness.precompile import compile_everything

    wall = compile_everything(args.jobs or default_jobs())
    print(f"compiled in {wall:.1f} s (numba's cache: the next runs of this version load it)")
    return 0


def _add_compile(c: argparse.ArgumentParser) -> None:
    c.add_argument("--jobs", type=int, default=None, help="processes (default: CPU count)")
    c.set_defaults(func=_cmd_compile)


def _add_describe(d: argparse.ArgumentParser) -> None:
    d.add_argument("--gait", default="opensim_subject01")
    d.add_argument("--rails", type=int, default=None)
    d.set_defaults(func=_cmd_describe)


# exo COMMAND: one-line help and what adds the command's options. A command's options (and the
# modules they take defaults and choices from) are built only when that command is run, so that
# `exo --help` or `exo gait list` do not pay for importing SciPy, numba or the harness.
COMMANDS: dict[str, tuple[str, Adder | Nested]] = {
    "simulate": ("simulate gait cycles with the feed-forward + PD baseline; trace, summary, plot", _add_simulate),
    "mpc-figure": ("mpc-long: predicted vs realised tracking errors of one episode (PNG)", _add_mpc_figure),
    "fit-cgb": ("grey-box estimation of the MedSwing compass-gait biped from a gait's swing", _add_fit_cgb),
    "fit-grf": ("identify the ground-contact model from a gait's measured GRF", _add_fit_grf),
    "gait": (
        "gait data: list shipped cycles, check a CSV, import a recording, rebuild the default",
        Nested(_add_gait, "action", GAIT_ACTIONS),
    ),
    "train": ("train a learned controller (PPO, SAC; a registry of trainers): checkpoints, logs, policy", _add_train),
    "compare": (cli_eval.COMPARE_HELP, cli_eval.add_compare),
    "leaderboard": (cli_eval.LEADERBOARD_HELP, cli_eval.add_leaderboard),
    "best-found": (cli_eval.BEST_FOUND_HELP, cli_eval.add_best_found),
    "oracle": ("the former name of best-found (an alias)", cli_eval.add_best_found),
    "sweep": (cli_eval.SWEEP_HELP, cli_eval.add_sweep),
    "describe": ("print the environment's spaces and force levels", _add_describe),
    "compile": (
        "compile every kernel and controller once into numba's cache (a fresh install's first run)",
        _add_compile,
    ),
}


# An example line for every command's --help (a command whose adder sets its own epilog keeps it).
EXAMPLES: dict[str, str] = {
    "simulate": "exo simulate --out results/sim",
    "mpc-figure": "exo mpc-figure --out results/mpc_long_prediction.png",
    "fit-cgb": "exo fit-cgb --gait opensim_subject01 --out my_cgb.yaml",
    "fit-grf": "exo fit-grf --gait my_walk.csv --out configs/contact/my_walk.yaml",
    "gait": "exo gait list",
    "gait list": "exo gait list",
    "gait check": "exo gait check my_walk.csv",
    "gait build-default": "exo gait build-default",
    "gait import": "exo gait import --trc walk.trc --mot walk_grf.mot --osim model.osim --name my_walk",
    "train": "exo train ppo --config configs/ppo.yaml --out runs/ppo",
    "compare": "exo compare --controllers pd-fsa2 mpc-long --scenarios nominal large-noise --seeds 5 --out results/c",
    "leaderboard": "exo leaderboard --quick --out results/leaderboard-quick",
    "best-found": "exo best-found --gait sm2019_2014004_c4 --switch-budgets 12 16 20 --out results/bf",
    "oracle": "exo oracle --quick --out results/bf        (the former name of exo best-found)",
    "sweep": "exo sweep long-horizon --seeds 3 --out results/sweep",
    "describe": "exo describe",
    "compile": "exo compile --jobs 2",
}


def _with_example(p: argparse.ArgumentParser, command: str) -> None:
    """Add the example line of ``command`` to its help (after its options), unless it has one."""
    example = EXAMPLES.get(command)
    if example and not p.epilog:
        p.epilog = f"example: {example}"


def _first_positional(argv: Sequence[str]) -> str | None:
    """The sub-command named in ``argv`` (its first token that is not an option), if any."""
    return next((a for a in argv if not a.startswith("-")), None)


def _add_lazily(
    sub: argparse._SubParsersAction,
    table: dict[str, tuple[str, Adder | Nested]],
    argv: Sequence[str] | None,
    prefix: str = "",
) -> None:
    """Register every sub-command of ``table`` with its help; give options only to the one that
    ``argv`` names (all of them when ``argv`` is None)."""
    wanted = None if argv is None else _first_positional(argv)
    for name, (help_text, add) in table.items():
        p = sub.add_parser(name, help=help_text, formatter_class=argparse.RawDescriptionHelpFormatter)
        if argv is not None and name != wanted:
            continue
        if isinstance(add, Nested):
            add.add(p)
            rest = None if argv is None else list(argv)[list(argv).index(name) + 1 :]
            _add_lazily(p.add_subparsers(dest=add.dest, required=True), add.actions, rest, prefix=f"{name} ")
        else:
            add(p)
        _with_example(p, prefix + name)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``exo`` parser: with ``argv``, only the sub-command it names gets its options (what
    :func:`main` parses); without, every sub-command does (the whole interface, for inspection)."""
    p = argparse.ArgumentParser(prog="exo", description="Digital-hydraulic knee exoskeleton benchmark")
    sub = p.add_subparsers(dest="command", required=True)
    _add_lazily(sub, COMMANDS, argv)
    return p


def main(argv: list[str] | None = None) -> int:
    """``exo ARGS`` (``argv`` None: this process's command line); returns the exit status."""
    as_command = argv is None
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(argv).parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (OSError, ValueError) as exc:  # bad input or an unwritable output: one line naming it
        print(f"exo {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C, or a stop signal that a training run turned into one
        # a stopped training run says what it kept and how to continue
        print(f"exo {args.command}: {exc or 'interrupted (nothing half-written was left behind)'}", file=sys.stderr)
        status = 128 + getattr(exc, "signum", signal.SIGINT)
        if as_command and args.command == "train":  # its checkpoint or policy is written: nothing is left to do
            _exit_now(status)
        return status


def _exit_now(status: int) -> None:
    """End an interrupted command without the interpreter's teardown, which takes seconds once
    torch is loaded (on two busy cores: 1.5 s after ``import torch`` alone, 3 s after a short
    training run) — the user asked to stop, and every file is already written."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


if __name__ == "__main__":
    sys.exit(main())
