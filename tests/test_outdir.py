"""Output directories: an unwritable location is refused before any work in one line naming
it, finished results are never thrown away, stale staging directories of killed runs are
removed, and ``exo simulate`` writes atomically."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from exo_env import outdir as O
from exo_env.paths import CONFIG_DIR
from exo_harness.cli import main

FAST_COMPARE = [
    "--controllers",
    "nearest-level",
    "--scenarios",
    "no-grf",
    "--seeds",
    "1",
    "--no-figures",
    "--jobs",
    "1",
]


def _no_work(*args, **kwargs):
    raise AssertionError("work started before the output location was checked")


def _commands(out):
    return {
        "compare": ["compare", *FAST_COMPARE, "--out", str(out)],
        "sweep": ["sweep", "--quick", "--out", str(out)],
        "simulate": ["simulate", "--out", str(out)],
        # the shipped configuration by its path: the default (configs/ppo.yaml) is relative to the cwd
        "train": ["train", "ppo", "--config", str(CONFIG_DIR / "ppo.yaml"), "--out", str(out)],
    }


def _forbid_work(monkeypatch):
    import exo_harness.compare
    import exo_harness.simulate
    import exo_harness.sweep

    monkeypatch.setattr(exo_harness.compare, "run_many", _no_work)
    monkeypatch.setattr(exo_harness.sweep, "run_many", _no_work)
    monkeypatch.setattr(exo_harness.simulate, "KneeExoEnv", _no_work)


def _one_line_naming(err: str, path) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0], err
    assert "Traceback" not in err


@pytest.mark.parametrize("command", ["compare", "sweep", "simulate", "train"])
def test_location_under_a_regular_file_is_refused_before_any_work(tmp_path, monkeypatch, capsys, command):
    """A path below a regular file cannot be created, even by root (permission bits aside)."""
    _forbid_work(monkeypatch)
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory\n")
    out = blocker / "sub" / "out"
    capsys.readouterr()
    assert main(_commands(out)[command]) == 2
    err = capsys.readouterr().err
    _one_line_naming(err, out)
    assert "not a directory" in err
    assert blocker.read_text() == "not a directory\n"


@pytest.fixture
def read_only_dir(tmp_path):
    """A directory this process cannot create entries in: a chmod'ed one, or for root (whom
    permission bits do not stop) sysfs, which refuses new entries to everyone."""
    if os.geteuid() != 0:
        parent = tmp_path / "ro"
        parent.mkdir()
        parent.chmod(0o555)
        yield parent
        parent.chmod(0o755)
        return
    sysfs = Path("/sys")
    probe = sysfs / f"exo-probe-{os.getpid()}"
    try:
        probe.mkdir()
    except OSError:
        yield sysfs
        return
    probe.rmdir()
    pytest.skip("running as root and /sys accepts new directories: no unwritable location to test with")


@pytest.mark.parametrize("command", ["compare", "simulate", "train"])
def test_read_only_directory_is_refused_before_any_work(read_only_dir, monkeypatch, capsys, command):
    _forbid_work(monkeypatch)
    out = read_only_dir / f"exo-out-{os.getpid()}"
    capsys.readouterr()
    assert main(_commands(out)[command]) == 2
    _one_line_naming(capsys.readouterr().err, out)
    assert not out.exists() and not O.partial_dirs(out)


def test_file_outputs_are_checked_before_the_work(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    capsys.readouterr()
    t0 = time.perf_counter()
    from tools.bench.__main__ import main as bench_main

    assert bench_main(["env", "--steps", "100000000", "--json", str(blocker / "b.json")]) == 2
    assert main(["fit-grf", "--out", str(blocker / "c.yaml")]) == 2
    assert time.perf_counter() - t0 < 5.0  # neither the benchmark nor the fit ran
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("not a directory" in line for line in err)


def test_results_that_cannot_replace_the_directory_are_kept(tmp_path, monkeypatch):
    """The finished staging directory survives a failed final rename, and the error says where."""
    from exo_harness.compare import run_compare

    out = tmp_path / "cmp"
    out.mkdir()
    (out / "old.txt").write_text("previous results\n")
    real_rename = os.rename

    def rename(src, dst):
        if os.fspath(dst) == os.fspath(out.absolute()) and O.PARTIAL_TAG in os.fspath(src):
            raise PermissionError(13, "Permission denied", os.fspath(dst))
        return real_rename(src, dst)

    monkeypatch.setattr(O.os, "rename", rename)
    with pytest.raises(O.OutputDirError, match="kept in") as info:
        run_compare(
            out,
            controllers=["nearest-level"],
            scenarios=["no-grf"],
            seeds=1,
            jobs=1,
            overwrite=True,
            figures=False,
            progress=None,
        )
    kept = O.partial_dirs(out)
    assert len(kept) == 1 and str(kept[0]) in str(info.value) and "Permission denied" in str(info.value)
    records = json.loads((kept[0] / "summary.json").read_text())
    assert [r["controller"] for r in records] == ["nearest-level"]
    assert (kept[0] / "traces" / "nearest-level__no-grf__0.csv").is_file()
    assert sorted(p.name for p in out.iterdir()) == ["old.txt"]  # the previous directory is back
    # the next run leaves kept results alone and says where they are
    notes = []
    fresh = O.staging_dir(out, notice=notes.append)
    assert kept[0].is_dir() and any(str(kept[0]) in n and "finished results" in n for n in notes)
    shutil.rmtree(fresh)


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_stale_staging_directories_of_killed_runs_are_removed(tmp_path):
    out = tmp_path / "res"
    dead = _dead_pid()
    recorded = tmp_path / f".res{O.PARTIAL_TAG}{dead}-0000aaaa"
    recorded.mkdir()
    (recorded / O.OWNER_FILE).write_text(json.dumps({"pid": dead, "host": O.socket.gethostname()}))
    (recorded / "trace.csv").write_text("t\n0\n")
    unrecorded = tmp_path / f".res{O.PARTIAL_TAG}{dead}-0000bbbb"  # named with its PID only
    unrecorded.mkdir()
    other = tmp_path / f".other{O.PARTIAL_TAG}{dead}-0000cccc"  # another output's: not ours to remove
    other.mkdir()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        running = tmp_path / f".res{O.PARTIAL_TAG}{live.pid}-0000dddd"
        running.mkdir()
        (running / O.OWNER_FILE).write_text(
            json.dumps({"pid": live.pid, "host": O.socket.gethostname(), "process_start": O._process_start(live.pid)})
        )
        notes = []
        staging = O.staging_dir(out, notice=notes.append)
    finally:
        live.kill()
        live.wait()
    assert not recorded.exists() and not unrecorded.exists()
    assert other.is_dir() and running.is_dir()
    assert len(notes) == 1 and str(running) in notes[0] and "may still be running" in notes[0]
    assert json.loads((staging / O.OWNER_FILE).read_text())["pid"] == os.getpid()
    # once its owner has ended, the next run removes it
    O.clean_stale_partials(out, notice=notes.append)
    assert not running.exists() and staging.is_dir()  # this process's own staging directory stays


def test_simulate_is_atomic(tmp_path, monkeypatch):
    """An error after the trace is written leaves neither DIR nor a staging directory; a complete
    run leaves exactly trace.csv, summary.json and run.png."""
    import exo_harness.simulate as S

    out = tmp_path / "sim"
    env_kwargs = {"gait": "opensim_subject01", "noise": "none", "grf": "none", "n_cycles": 1}

    def broken_plot(*args, **kwargs):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(S, "plot_run", broken_plot)
    with pytest.raises(RuntimeError, match="figure failed"):
        S.simulate_to_dir(out, env_kwargs)
    assert list(tmp_path.iterdir()) == []
    monkeypatch.undo()
    S.simulate_to_dir(out, env_kwargs)
    assert sorted(p.name for p in out.iterdir()) == ["run.png", "summary.json", "trace.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sim"]
    with pytest.raises(FileExistsError, match="not empty"):
        S.simulate_to_dir(out, env_kwargs)


def test_atomic_files_get_the_permissions_of_a_plainly_created_file(tmp_path):
    # a temporary file from mkstemp is private (0600); the published file must not stay so
    from exo_harness.trace import write_csv_atomic, write_text_atomic

    old = os.umask(0o022)
    try:
        plain = tmp_path / "plain.txt"
        plain.write_text("x")
        text = write_text_atomic(tmp_path / "a.json", "{}\n")
        table = write_csv_atomic(tmp_path / "a.csv", ["x"], [[1.0]])
    finally:
        os.umask(old)
    want = stat.S_IMODE(plain.stat().st_mode)
    assert want == 0o644
    assert stat.S_IMODE(text.stat().st_mode) == want
    assert stat.S_IMODE(table.stat().st_mode) == want
    assert not list(tmp_path.glob(".*.tmp"))
