"""The evaluation subcommands of ``exo``: ``compare``, ``best-found`` (alias ``oracle``) and ``sweep``.

``add_compare``, ``add_best_found`` and ``add_sweep`` give a sub-parser each command's options (the
``exo`` parser calls only the one of the command being run); ``add_subcommands(subparsers)``
registers all three.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import shlex
import signal
import sys
import threading
from pathlib import Path
from typing import Any


def _names(values: list[str] | None) -> list[str] | None:
    """``--controllers a b,c`` -> ``[a, b, c]`` (spaces or commas)."""
    if not values:
        return None
    return [n for v in values for n in v.split(",") if n]


def _yaml_value(text: str) -> Any:
    """A ``--param`` value as YAML (``4``, ``true``, ``[1, 2]``, ``mpc``), where a number YAML 1.1
    reads as text (``1e-3``) is a number."""
    import yaml

    def number(v: Any) -> Any:
        if isinstance(v, list):
            return [number(x) for x in v]
        if isinstance(v, str):
            try:
                return float(v) if v.strip().lower() not in ("nan", "inf", "-inf", "+inf", "infinity") else v
            except ValueError:
                return v
        return v

    try:
        return number(yaml.safe_load(text))
    except yaml.YAMLError as exc:
        raise ValueError(f"not a YAML value: {exc}".replace("\n", " ")) from None


def parse_param(text: str) -> tuple[str, str, Any]:
    """``CONTROLLER.KEY=VALUE`` -> (controller, key, value); the controller may be ``NAME@LABEL``
    or ``package.module:attribute`` (the key is what follows the last dot before ``=``)."""
    lhs, sep, value = text.partition("=")
    controller, dot, key = lhs.strip().rpartition(".")
    if not sep or not dot or not controller or not key.isidentifier():
        raise ValueError(f"--param {text!r}: expected CONTROLLER.KEY=VALUE (e.g. mpc-long.horizon=4)")
    try:
        return controller, key, _yaml_value(value)
    except ValueError as exc:
        raise ValueError(f"--param {text!r}: {exc}") from None


def read_params_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """A ``--params`` YAML file: a mapping controller -> {parameter: value}."""
    import yaml

    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"--params {path}: cannot read it: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"--params {path}: not valid YAML: {exc}".replace("\n", " ")) from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ValueError(f"--params {path}: expected a mapping CONTROLLER: {{KEY: VALUE}}, got {type(doc).__name__}")
    out: dict[str, dict[str, Any]] = {}
    for name, params in doc.items():
        if not isinstance(params, dict):
            raise ValueError(
                f"--params {path}: the parameters of {name!r} must be a mapping KEY: VALUE, got {type(params).__name__}"
            )
        bad = [k for k in params if not isinstance(k, str)]
        if bad:
            raise ValueError(f"--params {path}: controller {name!r}: parameter name {bad[0]!r} is not a string")
        out[str(name)] = dict(params)
    return out


def controller_params_of(params_file: str | None, assignments: list[str] | None) -> dict[str, dict[str, Any]]:
    """The controller parameters of ``--params FILE`` updated by each ``--param C.K=V`` in order."""
    out = read_params_file(params_file) if params_file else {}
    for text in assignments or []:
        controller, key, value = parse_param(text)
        out.setdefault(controller, {})[key] = value
    return out


@contextlib.contextmanager
def _terminate_cleanly():
    """SIGTERM raises SystemExit while a command runs, so that its staging directory is removed
    as on Ctrl-C (the default action would kill the process on the spot)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _command_line(argv0: str = "exo") -> str:
    return " ".join([argv0] + [shlex.quote(a) for a in sys.argv[1:]]) if len(sys.argv) > 1 else ""


def _rails_valid(command: str, rails: int) -> bool:
    """Whether ``--rails`` is a rail count the hydraulics accept; prints the reason when not."""
    from exo_env.params import ConfigError
    from exo_env.plant.hydraulics import HydraulicParams

    try:
        HydraulicParams().with_rails(rails)
    except ConfigError as exc:
        print(f"exo {command}: --rails: {exc}", file=sys.stderr)
        return False
    return True


def compare_request(args: argparse.Namespace) -> Any:
    """``exo compare``'s options as one checked, frozen request (:class:`exo_harness.request.
    CompareRequest`): what the command line decides (the defaults of ``--quick`` and ``--gait``,
    ``--policy`` and ``--cgb``, the default scenarios a walker cannot build, left out and said)
    here, everything else by :meth:`CompareRequest.build`; ``ValueError`` names the option."""
    from exo_harness.compare import QUICK
    from exo_harness.envs import profile
    from exo_harness.harness import registered_controllers, unavailable_scenarios
    from exo_harness.request import DEFAULT_SEEDS, CompareRequest

    env = args.env
    prof = profile(env)
    if env != "knee-exo" and args.policy is not None:
        raise ValueError(f"--policy: knee-exo option(s), not for --env {env}")
    if env == "knee-exo" and args.cgb is not None:
        raise ValueError("--cgb: a med-swing option, not for --env knee-exo")
    env_options: dict[str, Any] = {}
    if env == "med-swing":
        from exo_harness.med_swing import CGB_OPTION, TABLE2, WALKER

        # a walker named by --gait is simulated as itself unless --cgb table2 keeps the thesis's
        # plant; a gait without a fitted CGB (a user's own, before exo fit-cgb) stays on Table II
        basis = args.cgb or (WALKER if args.gait is not None else TABLE2)
        if args.cgb is None and basis == WALKER and not _has_fitted_cgb(args.gait):
            print(
                f"exo compare: gait {args.gait!r} has no fitted CGB (its sidecar's 'cgb_params'; exo fit-cgb "
                "fits one): the thesis's Table II walker stands in (--cgb table2)",
                file=sys.stderr,
            )
            basis = TABLE2
        env_options = {CGB_OPTION: basis} if basis != TABLE2 else {}
    seeds = args.seeds if args.seeds is not None else (QUICK["seeds"] if args.quick else DEFAULT_SEEDS)
    controllers = _names(args.controllers) or registered_controllers(env)
    if args.quick and not args.controllers and prof.quick_controllers:
        controllers = [c for c in controllers if c in prof.quick_controllers]
    scenarios = _names(args.scenarios) or list((prof.quick_scenarios if args.quick else ()) or prof.default_scenarios)
    if prof.leaves_out_unavailable and not args.scenarios and not args.gaits:
        # the defaults on a walker they cannot all be built on: the others run, the reasons said
        shown = args.gait if args.gait is not None else prof.default_gait
        left_out = unavailable_scenarios(scenarios, shown, env, env_options)
        if len(left_out) == len(scenarios):
            raise ValueError(f"no default scenario can be built on gait {shown!r}: {next(iter(left_out.values()))}")
        for name, why in left_out.items():
            print(f"exo compare: scenario {name!r} left out on gait {shown!r}: {why}", file=sys.stderr)
            scenarios.remove(name)
    controller_params = controller_params_of(args.params, args.param)
    if args.policy is not None:
        controller_params.setdefault("ppo", {})["policy_dir"] = _checked_policy(args.policy, controllers)
    return CompareRequest.build(
        args.out,
        controllers,
        scenarios,
        gait=args.gait,
        seeds=seeds,
        n_cycles=args.cycles,
        contact=args.contact,
        jobs=args.jobs,
        overwrite=args.overwrite,
        figures=not args.no_figures,
        figure_scenarios=QUICK["figure_scenarios"] if args.quick else None,
        command=_command_line(),
        controller_params=controller_params or None,
        best_found=args.best_found,
        rails=args.rails,
        env=env,
        backend=args.backend,
        env_options=env_options or None,
        gaits=_names(args.gaits),
        gait_figures=args.gait_figures,
    )


def _has_fitted_cgb(gait: str) -> bool:
    """Whether ``gait``'s sidecar names a fitted CGB (``cgb_params``); a gait that does not load is
    left to the request's checks, which name the problem."""
    from exo_env.gait import load_gait

    try:
        return bool(load_gait(gait).meta.get("cgb_params"))
    except (OSError, ValueError):
        return True


def _checked_policy(policy: str, controllers: list[str]) -> str:
    """``--policy DIR``: the directory of a policy the ``ppo`` controller can read."""
    if "ppo" not in controllers:
        raise ValueError(
            "--policy sets the policy of the 'ppo' controller, which is not among "
            f"{controllers} (add it with --controllers; it is registered when agents/policies/ppo holds a "
            "policy)"
        )
    if not (Path(policy) / "policy.json").is_file():
        raise ValueError(f"--policy {policy}: no policy.json there (a run directory of exo train ppo)")
    if not (Path(policy) / "policy_weights.npz").is_file() and importlib.util.find_spec("torch") is None:
        raise ValueError(
            f"--policy {policy}: no policy_weights.npz there, and reading its policy.zip "
            "needs torch (the RL extras); export it where torch is installed: python -m agents.mlp_policy "
            f"{policy}"
        )
    return str(policy)


def _cmd_compare(args: argparse.Namespace) -> int:
    from exo_harness.compare import execute
    from exo_harness.compare_gaits import execute_gaits
    from exo_harness.harness import RunError
    from exo_harness.ray_backend import BackendUnavailableError, backend_runtime

    try:
        request = compare_request(args)
    except ValueError as exc:
        print(f"exo compare: {exc}", file=sys.stderr)
        return 2
    r = request
    where = f"{len(r.gaits)} gait(s) {', '.join(r.gaits)}" if r.several_gaits else f"gait '{r.gait}'"
    swept = f" ({r.points} parameter points)" if r.points != len(r.scenarios) else ""
    model = f" (the CGB: {r.env_options['cgb_basis']})" if "cgb_basis" in r.env_options else ""
    print(
        f"exo compare: {r.env}, {len(r.controllers)} controller(s) × {len(r.scenarios)} scenario(s){swept} × "
        f"{len(r.seeds)} seed(s) = {r.n_runs} runs on {where}{model} -> {r.out}",
        flush=True,
    )
    try:
        with _terminate_cleanly(), backend_runtime(r.backend, args.ray_address):
            res = execute_gaits(r) if r.several_gaits else execute(r)
    except (RunError, BackendUnavailableError) as exc:
        print(f"exo compare: {exc}", file=sys.stderr)
        return 2
    if r.several_gaits:
        print(
            f"wrote {r.out / 'summary.md'} (per gait and over gaits), summary.csv, summary.json, "
            "aggregate.json, "
            + ("" if args.no_figures else "figures/compare__gaits__*.png, ")
            + f"and per gait the single-gait layout in {r.out}/GAIT/"
            + (" (with its figures)" if args.gait_figures and not args.no_figures else " (no figures: --gait-figures)")
            + f" in {res.wall_time_s:.1f} s"
        )
        return 0
    print(
        f"wrote {r.out / 'summary.md'}, summary.csv, summary.json, aggregate.json, traces/"
        + ("" if args.no_figures else ", figures/")
        + f" in {res.wall_time_s:.1f} s"
    )
    return 0


def _cmd_best_found(args: argparse.Namespace) -> int:
    from exo_env.outdir import check_writable_dir
    from exo_harness import best_found as B

    out = Path(args.out)
    if (out / "best_found.json").exists() and not args.overwrite:
        print(f"exo best-found: {out / 'best_found.json'} exists (pass --overwrite to replace it)", file=sys.stderr)
        return 2
    check_writable_dir(out)  # before the search, not after it
    quick = B.QUICK if args.quick else {}
    beam = args.beam or quick.get("beam", B.DEFAULT_BEAM)
    per_level = args.per_level or quick.get("per_level", B.DEFAULT_PER_LEVEL)
    sw = args.switch_weights or quick.get("switch_weights", B.DEFAULT_SWITCH_WEIGHTS)
    ew = (
        args.energy_weights
        if args.energy_weights is not None
        else quick.get("energy_weights", B.DEFAULT_ENERGY_WEIGHTS)
    )
    esw = B.ENERGY_FRONT_SWITCH_WEIGHT if args.energy_front_switch_weight is None else args.energy_front_switch_weight
    budgets = args.switch_budgets or ()
    env_kwargs = {} if args.rails is None else {"pressure_rails": args.rails}
    n = len(B.weight_grid(sw, ew, esw, budgets))
    print(
        f"exo best-found: gait '{args.gait}', {n} searches, beam {beam} (≤ {per_level} per force level) -> {out}",
        flush=True,
    )

    def progress(done: int, total: int, p, elapsed: float) -> None:
        m = p["metrics"]
        budget = "" if p.get("max_switches") is None else f", ≤ {p['max_switches']} switches"
        print(
            f"[{done}/{total}] w_sw {p['switch_weight']:g}, w_E {p['energy_weight']:g}, w_ė {p['rate_weight']:g}"
            f"{budget}: e_φ2 {m['e_pos_rms_deg']:.3f}°, e_φ̇2 {m['e_vel_rms_rad_s']:.3f} rad/s, "
            f"{m['n_force_switches']} switches, E_in {m['energy_in_j']:.1f} J  ({p['search_time_s']:.1f} s; "
            f"{elapsed:.0f} s elapsed)",
            flush=True,
        )

    try:
        with _terminate_cleanly():
            doc = B.run_best_found(
                args.gait,
                sw,
                ew,
                beam=beam,
                per_level=per_level,
                n_steps=args.steps,
                env_kwargs=env_kwargs,
                jobs=args.jobs,
                progress=progress,
                energy_switch_weight=esw,
                rate_weight=args.rate_weight,
                budgets=budgets,
            )
            doc["command"] = _command_line()
            paths = B.write_best_found(doc, out, figure=not args.no_figures)
    except ValueError as exc:
        print(f"exo best-found: {exc}", file=sys.stderr)
        return 2
    print(
        "switches front: "
        + ", ".join(
            f"{doc['points'][i]['metrics']['n_force_switches']} sw {doc['points'][i]['metrics']['e_pos_rms_deg']:.3f}°"
            for i in doc["front_switches"]
        )
    )
    print(f"wrote {', '.join(str(p) for p in paths)} in {doc['wall_time_s']:.1f} s ({doc['jobs']} process(es))")
    return 0


def _cmd_leaderboard(args: argparse.Namespace) -> int:
    from exo_harness.harness import RunError
    from exo_harness.leaderboard import run_leaderboard

    controllers = _names(args.controllers)
    try:
        controller_params = controller_params_of(args.params, args.param)
        with _terminate_cleanly():
            res = run_leaderboard(
                args.out,
                controllers=controllers,
                quick=args.quick,
                jobs=args.jobs,
                overwrite=args.overwrite,
                figures=not args.no_figures,
                best_found=not args.no_best_found,
                controller_params=controller_params or None,
                command=_command_line(),
            )
    except (RunError, ValueError) as exc:
        print(f"exo leaderboard: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    print(
        f"wrote {out / 'leaderboard.md'}, leaderboard.csv, leaderboard.json, runs.json"
        + ("" if args.no_figures else ", figures/")
        + f" in {res.wall_time_s:.1f} s"
    )
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from exo_harness.harness import RunError
    from exo_harness.ray_backend import BackendUnavailableError, backend_runtime
    from exo_harness.sweep import run_sweep

    seeds = args.seeds if args.seeds is not None else (1 if args.quick else 3)
    if args.rails is not None and not _rails_valid("sweep", args.rails):
        return 2
    try:
        with _terminate_cleanly(), backend_runtime(args.backend, args.ray_address):
            res = run_sweep(
                args.out,
                studies=_names(args.studies),
                seeds=seeds,
                gait=args.gait,
                jobs=args.jobs,
                overwrite=args.overwrite,
                quick=args.quick,
                command=_command_line(),
                backend=args.backend,
                rails=args.rails,
            )
    except (RunError, BackendUnavailableError) as exc:
        print(f"exo sweep: {exc}", file=sys.stderr)
        return 2
    print(
        f"wrote {', '.join(f'{n}.csv/.png' for n in res.outcomes)} and sweep.json into {args.out} "
        f"in {res.wall_time_s:.1f} s"
    )
    return 0


COMPARE_HELP = "run controllers × scenarios × seeds; thesis-style tables, traces and figures"
BEST_FOUND_HELP = (
    "best-found valve sequences on a gait (true simulator, future known): reachable points, a target, not a limit"
)
SWEEP_HELP = "the thesis's tuning studies (Figs. 4.7–4.10, 4.15–4.21) as CSV + PNG"
LEADERBOARD_HELP = (
    "the protocol's table: every controller × test walkers × scenarios × evaluation seeds, with intervals"
)


def add_subcommands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``exo compare``, ``exo best-found`` (alias ``oracle``) and ``exo sweep`` with all their options."""
    add_compare(subparsers.add_parser("compare", help=COMPARE_HELP))
    add_best_found(subparsers.add_parser("best-found", aliases=["oracle"], help=BEST_FOUND_HELP))
    add_sweep(subparsers.add_parser("sweep", help=SWEEP_HELP))


def add_compare(c: argparse.ArgumentParser) -> None:
    """The options of ``exo compare``."""
    from exo_env.env import DEFAULT_GAIT
    from exo_harness.knee_exo import SCENARIOS, THESIS_SCENARIOS
    from exo_harness.med_swing import MED_SCENARIOS
    from exo_harness.ray_backend import add_backend_arguments
    from exo_harness.registry import env_keys

    c.description = (
        "Run every controller on the thesis's scenarios and write DIR/summary.json, summary.md, "
        "summary.csv (the layout of the thesis's Tables 5.1, 6.1, 6.2 with its numbers beside ours), "
        "aggregate.json, traces/CONTROLLER__SCENARIO__SEED.csv and figures/*.png."
    )
    c.add_argument(
        "--env",
        default="knee-exo",
        choices=list(env_keys()),
        help="the environment: knee-exo (KneeExo-v0, default) or med-swing (MedSwing-v0)",
    )
    c.add_argument(
        "--controllers",
        nargs="+",
        metavar="NAME",
        help="controller names registered for the environment (default: every default one), or "
        "package.module:attribute for a controller class or factory of your own; NAME@LABEL is a variant of "
        "NAME with parameters of its own (--param NAME@LABEL.KEY=VALUE), shown as NAME@LABEL",
    )
    c.add_argument(
        "--scenarios",
        nargs="+",
        metavar="NAME",
        help=f"knee-exo scenarios: {', '.join(SCENARIOS)} (default: {' '.join(THESIS_SCENARIOS)}); med-swing "
        f"scenarios: {', '.join(MED_SCENARIOS)} (default: all)",
    )
    c.add_argument(
        "--gait", default=None, help=f"shipped gait name or path to a gait CSV (default: knee-exo {DEFAULT_GAIT})"
    )
    c.add_argument(
        "--cgb",
        choices=("table2", "walker"),
        default=None,
        help="med-swing: the compass-gait biped that stands for the thesis's Table II in every scenario, as plant "
        "and as the controllers' model: 'table2' (the thesis's; the default without --gait) or 'walker' (the CGB "
        "fitted to the gait's own swing, its sidecar's cgb_params; the default with --gait)",
    )
    c.add_argument("--seeds", type=int, default=None, help="number of seeds, 0 … N-1 (default 5; --quick: 1)")
    c.add_argument("--cycles", type=int, default=None, help="gait cycles per run (default 1)")
    c.add_argument(
        "--gaits",
        nargs="+",
        metavar="NAME|PATH",
        help="compare on several gaits (shipped names, CSV paths, or 'all' = every shipped gait; "
        "'train'/'validation'/'test' come with the gait library's split): runs in parallel, tables and a figure "
        "per gait and over gaits, the single-gait layout per gait in DIR/GAIT/",
    )
    c.add_argument(
        "--contact",
        nargs="+",
        default=None,
        metavar="NAME_OR_YAML",
        help="ground-contact model for the GRF-model scenarios, one per gait (default: each gait's own: "
        "its sidecar's 'contact_params', else configs/contact/GAIT.yaml)",
    )
    c.add_argument(
        "--rails", type=int, default=None, help="pressure rails of every run (default: the configuration's, 2)"
    )
    c.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="worker processes (default: the CPU count; --backend ray: runs at a time, default: all the runtime takes)",
    )
    add_backend_arguments(c)
    c.add_argument(
        "--policy",
        default=None,
        metavar="DIR",
        help="evaluate this policy as 'ppo' (a run directory of exo train ppo; default: the shipped one; "
        "read as JSON and tensors, no pickle: safe to load from elsewhere)",
    )
    c.add_argument(
        "--param",
        action="append",
        default=None,
        metavar="CONTROLLER.KEY=VALUE",
        help="a constructor parameter of one of --controllers (repeatable; VALUE is read as YAML: 4, 1e-3, true, "
        "[1, 2]), e.g. mpc-long.horizon=4; name a variant NAME@LABEL in --controllers to run one controller "
        "with two settings: --controllers mpc-long mpc-long@lag --param mpc-long@lag.force_lag=true",
    )
    c.add_argument(
        "--params",
        default=None,
        metavar="FILE.yaml",
        help="controller parameters from a YAML mapping CONTROLLER: {KEY: VALUE} (--param entries override it); "
        "recorded in aggregate.json's settings and in every run's record (summary.json, config.controller_params)",
    )
    c.add_argument(
        "--quick",
        action="store_true",
        help="demo size: one seed, run figures for the nominal scenario only (MedSwing: the nominal, "
        "reference-sweep-coarse and mismatch-random scenarios, and without --controllers the thesis's "
        "controllers as it wrote them, their corrected and landing-aware forms and the agents)",
    )
    c.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    c.add_argument(
        "--gait-figures",
        action="store_true",
        help="--gaits: draw each gait's figures too (DIR/GAIT/figures/: the run figures of every controller × "
        "scenario, which take longer than the runs); by default only the over-gaits figures "
        "DIR/figures/compare__gaits__SCENARIO.png",
    )
    c.add_argument(
        "--best-found",
        "--oracle",
        dest="best_found",
        default=None,
        metavar="BEST_FOUND_JSON",
        help="a best_found.json of `exo best-found` on the same gait: show its reachable points in summary.md "
        "(--oracle: the option's former name)",
    )
    c.add_argument("--out", required=True, help="output directory")
    c.add_argument("--overwrite", action="store_true", help="replace a non-empty output directory")
    c.set_defaults(func=_cmd_compare)


def add_best_found(o: argparse.ArgumentParser) -> None:
    """The options of ``exo best-found`` (``exo oracle``, its former name)."""
    from exo_env.env import DEFAULT_GAIT

    o.description = (
        "Best-found valve sequences: a beam search over valve sequences on the true simulator (noise none, the "
        "whole episode known) for a grid of switching and energy weights and switch budgets; every best sequence "
        "is replayed through env.step and scored with the harness's metrics on the rows a controller is scored "
        "on. A sequence found is reachable: its cost bounds the optimal cost from above; it is a target for "
        "controllers, not a limit. Writes DIR/best_found.json, best_found.csv and best_found.png (e_φ2,rms "
        "against force switches and against supply energy)."
    )
    o.epilog = "example: exo best-found --gait sm2019_2014004_c4 --switch-budgets 12 16 20 --quick --out results/bf"
    o.add_argument("--gait", default=DEFAULT_GAIT, help="shipped gait name or path to a gait CSV")
    o.add_argument("--rails", type=int, default=None, help="pressure rails (default: the configuration's, 2)")
    o.add_argument("--beam", type=int, default=None, help="sequences kept per step (default 256; --quick 16)")
    o.add_argument(
        "--per-level",
        type=int,
        default=None,
        help="at most this many kept sequences ending on one force level (default 24; --quick 4)",
    )
    o.add_argument(
        "--switch-weights",
        type=float,
        nargs="+",
        default=None,
        metavar="W",
        help="switching weights w_sw [deg² per force switch] of the switches front",
    )
    o.add_argument(
        "--energy-weights",
        type=float,
        nargs="*",
        default=None,
        metavar="W",
        help="energy weights w_E [deg² per J] of the energy front (at the switching weight "
        "--energy-front-switch-weight; none given: no energy front)",
    )
    o.add_argument(
        "--energy-front-switch-weight",
        type=float,
        default=None,
        metavar="W",
        help="the switching weight of the energy front's points (default 0.2)",
    )
    o.add_argument(
        "--switch-budgets",
        type=int,
        nargs="+",
        default=None,
        metavar="B",
        help="also one search per budget B of force switches (a hard cap, at the switching weight that spends "
        "about B switches unconstrained): points of the switches front at those budgets",
    )
    o.add_argument(
        "--rate-weight",
        type=float,
        default=0.0,
        metavar="W",
        help="rate-error weight w_ė [deg² per (rad/s)²] of every point: the objective adds w_ė Σ ė_φ2² (default 0)",
    )
    o.add_argument(
        "--steps", type=int, default=None, help="search only the first N control steps (default: the episode)"
    )
    o.add_argument("--jobs", type=int, default=None, help="worker processes over the weight grid (default: CPU count)")
    o.add_argument("--quick", action="store_true", help="a short run: small beam, four weight pairs")
    o.add_argument("--no-figures", action="store_true", help="skip best_found.png")
    o.add_argument("--out", required=True, help="output directory")
    o.add_argument("--overwrite", action="store_true", help="replace existing best-found files in DIR")
    o.set_defaults(func=_cmd_best_found)


def add_leaderboard(b: argparse.ArgumentParser) -> None:
    """The options of ``exo leaderboard``."""
    from exo_harness.protocol import EVALUATION_SEEDS, SCENARIOS

    b.description = (
        "The benchmark's protocol (docs/PROTOCOL.md): every controller on the gait library's test walkers × the "
        f"scenarios {', '.join(SCENARIOS)} × the evaluation seeds {EVALUATION_SEEDS[0]}-{EVALUATION_SEEDS[-1]}, "
        "which no tuning may use. Writes leaderboard.md (means with 95 % bootstrap intervals over walker × seed, "
        "the paired difference to the best MPC), leaderboard.csv, leaderboard.json (protocol version, code "
        "revision, hashes of gaits, configurations and policies), runs.json and Pareto figures with the "
        "best-found sequences' points."
    )
    b.epilog = (
        "examples: exo leaderboard --out results/leaderboard --jobs 2\n"
        "          exo leaderboard --quick --out results/leaderboard-quick\n"
        "          exo leaderboard --controllers mpc-long mypkg.ctrl:MyController --out results/mine"
    )
    b.formatter_class = argparse.RawDescriptionHelpFormatter
    b.add_argument(
        "--controllers",
        nargs="+",
        default=None,
        metavar="NAME",
        help="registered ids, NAME@LABEL variants or package.module:Class of your own (default: every registered one)",
    )
    b.add_argument("--param", action="append", default=None, metavar="CONTROLLER.KEY=VALUE", help="as exo compare")
    b.add_argument("--params", default=None, metavar="FILE.yaml", help="as exo compare")
    b.add_argument(
        "--quick",
        action="store_true",
        help="a preview (the demo's): the first evaluation seed, nominal and realistic-sensors, "
        "a small best-found beam",
    )
    b.add_argument("--jobs", type=int, default=None, help="worker processes (default: CPU count)")
    b.add_argument("--no-best-found", action="store_true", help="skip the best-found sequences of each test walker")
    b.add_argument("--no-figures", action="store_true", help="skip the Pareto figures")
    b.add_argument("--out", required=True, help="output directory")
    b.add_argument("--overwrite", action="store_true", help="replace a non-empty output directory")
    b.set_defaults(func=_cmd_leaderboard)


def add_sweep(s: argparse.ArgumentParser) -> None:
    """The options of ``exo sweep``."""
    from exo_env.env import DEFAULT_GAIT
    from exo_harness.ray_backend import add_backend_arguments
    from exo_harness.sweep import STUDY_NAMES

    s.description = (
        "Tuning studies on the no-grf scenario (the long-* studies of mpc-long: nominal): "
        + ", ".join(STUDY_NAMES)
        + "."
    )
    s.add_argument(
        "studies", nargs="*", metavar="STUDY", help=f"studies to run (default: all): {', '.join(STUDY_NAMES)}"
    )
    s.add_argument("--seeds", type=int, default=None, help="number of seeds, 0 … N-1 (default 3; --quick: 1)")
    s.add_argument("--gait", default=DEFAULT_GAIT, help="shipped gait name or path to a gait CSV")
    s.add_argument(
        "--rails",
        type=int,
        default=None,
        help="pressure rails of every run (default: the configuration's, 2); recorded in sweep.json's settings "
        "and each CSV row's env_overrides",
    )
    s.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="worker processes (default: the CPU count; --backend ray: runs at a time, default: all the runtime takes)",
    )
    add_backend_arguments(s)
    s.add_argument("--quick", action="store_true", help="three points per study, one seed")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--overwrite", action="store_true", help="replace a non-empty output directory")
    s.set_defaults(func=_cmd_sweep)
