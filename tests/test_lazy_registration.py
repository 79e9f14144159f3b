"""``import exo_env`` registers the environments without importing Gymnasium: the registration
waits for Gymnasium's own import (``exo_env_autoregister``), so tools that never make an
environment (``exo gait list``, ``exo gait check``) do not pay for it, and ``gymnasium.make``
finds the environments whichever of the two packages is imported first."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
IDS = ("exo_env/KneeExo-v0", "exo_env/MedSwing-v0")


def _run(code: str, cwd: Path) -> list[str]:
    """``code`` in a fresh interpreter that sees this source tree (not an installed hook: the
    site directory's ``.pth`` files are those of this interpreter)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(REPO)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env, cwd=cwd)
    assert result.returncode == 0, result.stderr
    return result.stdout.split()


REGISTERED = f"print(all(i in gymnasium.registry for i in {IDS!r}))\n"


def test_import_exo_env_does_not_import_gymnasium_and_registers_when_it_loads(tmp_path):
    code = (
        "import sys\n"
        "import exo_env\n"
        "print('gymnasium' in sys.modules)\n"
        "import gymnasium\n" + REGISTERED + "print(gymnasium.spec('exo_env/KneeExo-v0').entry_point)\n"
    )
    assert _run(code, tmp_path) == ["False", "True", "exo_env.env:KneeExoEnv"]


def test_gymnasium_imported_first_registers_at_once(tmp_path):
    code = "import gymnasium\nimport exo_env\n" + REGISTERED
    assert _run(code, tmp_path) == ["True"]


def test_without_the_hook_module_registration_is_eager(tmp_path):
    # an environment where exo_env_autoregister cannot be imported: the old, eager registration
    code = "import sys\nsys.modules['exo_env_autoregister'] = None\nimport exo_env, gymnasium\n" + REGISTERED
    assert _run(code, tmp_path) == ["True"]


def test_gait_list_and_check_do_not_import_gymnasium(tmp_path):
    csv = REPO / "data" / "gait" / "sm2019_2014001_c4.csv"
    code = (
        "import contextlib, io, sys\n"
        "from exo_harness.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
        "    codes = [main(['gait', 'list']), main(['gait', 'check', sys.argv[1]])]\n"
        "print(codes == [0, 0], 'sm2019_2014001_c4' in out.getvalue(), 'gymnasium' in sys.modules)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(REPO)
    result = subprocess.run(
        [sys.executable, "-c", code, str(csv)], capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["True", "True", "False"]
