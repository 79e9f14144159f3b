"""The ``exo`` command line: start-up without the heavy libraries, and the lazily built parser
accepting exactly what the whole parser accepts."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from exo_env.paths import DATA_DIR
from exo_harness import cli

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("scipy", "torch", "numba", "matplotlib", "stable_baselines3")

# run `exo ARGS` in a fresh interpreter and print which of the libraries named in argv[1] it imported
_PROBE = """
import contextlib, io, json, sys
from exo_harness.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        code = main(sys.argv[2:])
    except SystemExit as exc:
        code = exc.code
print(json.dumps({"code": code, "heavy": sorted(m for m in json.loads(sys.argv[1]) if m in sys.modules)}))
"""


def _heavy_imports(*argv: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(HEAVY), *argv],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
        cwd=ROOT,  # this tree's sources, wherever pytest was started
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_help_imports_no_heavy_library():
    assert _heavy_imports("--help") == {"code": 0, "heavy": []}


def test_gait_list_and_train_help_import_no_heavy_library():
    assert _heavy_imports("gait", "list") == {"code": 0, "heavy": []}
    assert _heavy_imports("train", "--help") == {"code": 0, "heavy": []}


def test_gait_check_imports_no_heavy_library():
    # a library cycle with its own leg file: the check resolves and validates the leg too
    assert _heavy_imports("gait", "check", str(DATA_DIR / "gait" / "sm2019_2014001_c1.csv")) == {"code": 0, "heavy": []}
    assert _heavy_imports("gait", "check", "no_such_gait.csv") == {"code": 1, "heavy": []}


def _options(parser: argparse.ArgumentParser) -> dict[str, object]:
    """Every option string and positional of a parser and its sub-parsers, with default and choices."""
    found: dict[str, object] = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found.update({f"{name} {k}": v for k, v in _options(sub).items()})
        elif not isinstance(action, argparse._HelpAction):
            key = "/".join(action.option_strings) or action.dest
            found[key] = (action.default, action.choices, action.nargs, action.required)
    return found


def _sub(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[name]


_COMMAND_LINES = [[n] for n, (_, add) in cli.COMMANDS.items() if not isinstance(add, cli.Nested)]


@pytest.mark.parametrize("argv", _COMMAND_LINES + [["gait", action] for action in cli.GAIT_ACTIONS])
def test_the_lazy_parser_gives_the_named_command_all_its_options(argv):
    lazy, full = cli.build_parser(argv + ["--out", "x"]), cli.build_parser()
    lazy_sub, full_sub = _sub(lazy, argv[0]), _sub(full, argv[0])
    if len(argv) == 2:
        lazy_sub, full_sub = _sub(lazy_sub, argv[1]), _sub(full_sub, argv[1])
    assert _options(lazy_sub) == _options(full_sub)
    assert len(_options(full_sub)) > 0 or argv[-1] in ("list", "build-default")
    assert lazy_sub.description == full_sub.description
    # the other commands are listed (exo --help) but get no options
    others = [n for n in cli.COMMANDS if n != argv[0]]
    assert all(_options(_sub(lazy, n)) == {} for n in others)


def test_the_lazy_parser_parses_as_the_whole_one():
    argv = ["compare", "--controllers", "pd-fsa2,mpc-brute", "--quick", "--out", "d"]
    assert vars(cli.build_parser(argv).parse_args(argv)) == vars(cli.build_parser().parse_args(argv))
    argv = ["gait", "check", "g.csv"]
    assert cli.build_parser(argv).parse_args(argv).path == "g.csv"


def test_an_unknown_or_missing_command_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["nope"])
    assert exc.value.code == 2 and "invalid choice: 'nope'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        cli.main([])
    assert exc.value.code == 2 and "required: command" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        cli.main(["gait"])
    assert exc.value.code == 2 and "required: action" in capsys.readouterr().err


def test_toe_contact_has_one_definition_with_each_command_default():
    """exo fit-grf and exo gait import fit the same default structure, the roll-over one."""
    full = cli.build_parser()
    fit, imp = _options(_sub(full, "fit-grf")), _options(_sub(_sub(full, "gait"), "import"))
    assert fit["--toe-contact"] == ("after-heel", ("free", "after-heel"), None, False)
    assert imp["--toe-contact"] == ("after-heel", ("free", "after-heel"), None, False)
    helps = [
        next(a.help for a in _sub(p, name)._actions if "--toe-contact" in a.option_strings)
        for p, name in ((full, "fit-grf"), (_sub(full, "gait"), "import"))
    ]
    assert helps[0].split("; default")[0] == helps[1].split("; default")[0]
    assert "default after-heel" in helps[0] and "default after-heel" in helps[1]


def test_every_command_and_action_shows_an_example_in_its_help():
    """A newcomer's --help ends with a runnable example line for every exo command."""
    import argparse

    from exo_harness import cli

    def parsers(p: argparse.ArgumentParser, path: str = ""):
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    yield f"{path}{name}", sub
                    yield from parsers(sub, f"{path}{name} ")

    found = list(parsers(cli.build_parser()))
    assert {"compare", "leaderboard", "best-found", "gait import", "train"} <= {n for n, _ in found}
    aliases = {"oracle": "best-found"}  # the former name shows its new name's example
    for name, p in found:
        command = name.split()[0]
        assert p.epilog and f"exo {aliases.get(command, command)}" in p.epilog, f"exo {name} --help has no example"
