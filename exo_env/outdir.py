"""Output directories written atomically (``exo compare``, ``exo sweep``, ``exo simulate``).

A command writes its files into a hidden staging directory beside ``DIR``,
``.DIR.partial-PID-XXXXXXXX``, and renames it onto ``DIR`` when everything is written, so an
interrupted run never leaves a directory that looks complete:

* :func:`check_output_dir` runs before any work: ``DIR`` must be a directory (or absent), empty
  unless ``overwrite``, and its location writable (and ``DIR`` replaceable); otherwise an
  :class:`OutputDirError` (an ``OSError``) or ``FileExistsError`` names the path;
* the staging directory records its owner (PID, host, process start time) in ``.exo-owner.json``;
  staging directories of ``DIR`` whose owner has ended on this host (a killed run) are removed when
  the next run starts, the others (a run still going, another host) are left and reported;
* if the finished directory cannot be moved onto ``DIR`` (it changed meanwhile, a permission),
  the results are kept in the staging directory, marked as kept (never removed automatically)
  and the error says where they are.
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import shutil
import socket
import stat
import sys
import tempfile
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

PARTIAL_TAG = ".partial-"
OWNER_FILE = ".exo-owner.json"


class OutputDirError(OSError):
    """An output location that cannot be written or replaced; the message names the path."""


def _notice(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------ checks
def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists (the directory a ``mkdir -p`` starts in)."""
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _may_rename(path: Path) -> bool:
    """Whether this process may rename ``path`` within its parent: in a sticky directory (``/tmp``)
    only root and the owners of the entry or of the directory may."""
    parent = path.parent.stat()
    if not parent.st_mode & stat.S_ISVTX:
        return True
    uid = os.geteuid()
    return uid == 0 or uid == parent.st_uid or uid == path.lstat().st_uid


def _probe_create(base: Path, out: Path) -> None:
    """Create and remove a directory in ``base``: the only answer that holds for root, read-only
    mounts, ACLs and pseudo file systems alike (``os.access`` does not, e.g. for root on sysfs)."""
    try:
        os.rmdir(tempfile.mkdtemp(dir=base, prefix=".exo-write-check-"))
    except OSError as exc:
        raise OutputDirError(f"{out}: not writable ({base}: {exc.strerror or exc})") from None


def check_output_dir(out: str | Path, overwrite: bool) -> None:
    """Refuse, before any work, an ``out`` that is not a directory, a non-empty ``out`` unless
    ``overwrite``, and a location where ``out`` cannot be created or replaced."""
    out = Path(out).absolute()
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise FileExistsError(f"{out}: exists and is not a directory")
        try:
            non_empty = any(out.iterdir())
        except OSError as exc:
            raise OutputDirError(f"{out}: cannot be read ({exc.strerror})") from None
        if non_empty and not overwrite:
            raise FileExistsError(f"{out}: output directory is not empty (pass --overwrite to replace it)")
    base = _nearest_existing(out.parent)
    if not base.is_dir():
        raise OutputDirError(f"{out}: cannot be created, {base} is not a directory")
    _probe_create(base, out)
    if out.exists() and not _may_rename(out):
        raise OutputDirError(
            f"{out}: exists and cannot be replaced (owned by another user in the sticky directory {out.parent})"
        )


def check_writable_dir(path: str | Path) -> Path:
    """Create ``path`` (with parents) if needed and prove that files can be written into it
    (a run directory that is added to in place, as ``exo train``'s); ``OutputDirError`` otherwise."""
    path = Path(path).absolute()
    base = _nearest_existing(path)
    if not base.is_dir():
        raise OutputDirError(f"{path}: cannot be created, {base} is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path, prefix=".write-check-", suffix=".tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputDirError(f"{path}: not writable ({exc.strerror or exc})") from None
    return path


def check_output_file(path: str | Path) -> None:
    """Refuse, before any work, a file path that is a directory or whose location is not writable
    (``python -m tools.bench --json``, ``exo fit-grf --out``)."""
    path = Path(path).absolute()
    if path.is_dir():
        raise OutputDirError(f"{path}: is a directory, not a file")
    base = _nearest_existing(path.parent)
    if not base.is_dir():
        raise OutputDirError(f"{path}: cannot be created, {base} is not a directory")
    _probe_create(base, path)
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputDirError(f"{path}: not writable")


# ------------------------------------------------------------------------------ owners
def _process_start(pid: int) -> str | None:
    """The start time of process ``pid`` in clock ticks since boot (``/proc``; None elsewhere):
    tells a live owner from a later process that reuses its PID."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text.rsplit(")", 1)[1].split()[19]  # field 22 of proc(5); the name may hold spaces


def _alive(pid: int, start: str | None) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: a process of another user has this PID
        pass
    now = _process_start(pid)
    return start is None or now is None or now == start


def _owner_record() -> dict[str, Any]:
    pid = os.getpid()
    return {
        "pid": pid,
        "host": socket.gethostname(),
        "process_start": _process_start(pid),
        "created": time.time(),
        "command": " ".join(sys.argv),
    }


def _read_owner(partial: Path) -> dict[str, Any]:
    """The owner record of a staging directory; without one (an older version's), the PID in its
    name ``.DIR.partial-PID-XXXXXXXX``."""
    try:
        data = json.loads((partial / OWNER_FILE).read_text())
        if isinstance(data, dict):
            return data
    except (OSError, ValueError):
        pass
    try:
        return {"pid": int(partial.name.rsplit(PARTIAL_TAG, 1)[1].split("-")[0])}
    except (IndexError, ValueError):
        return {}


def partial_dirs(out: str | Path) -> list[Path]:
    """The staging directories of ``out`` beside it (``.OUT.partial-*``)."""
    out = Path(out).absolute()
    if not out.parent.is_dir():
        return []
    return sorted(
        p for p in out.parent.glob(f".{glob.escape(out.name)}{PARTIAL_TAG}*") if p.is_dir() and not p.is_symlink()
    )


def clean_stale_partials(out: str | Path, notice: Callable[[str], None] = _notice) -> list[Path]:
    """Remove the staging directories of ``out`` left by runs that were killed (owner process
    ended, on this host); report through ``notice`` those left alone (kept results, a run still
    going, another host's). Returns the ones left."""
    left = []
    host = socket.gethostname()
    for p in partial_dirs(out):
        owner = _read_owner(p)
        pid, where = owner.get("pid"), owner.get("host", host)
        if owner.get("kept"):
            notice(
                f"note: {p} holds finished results that could not be moved to {out} "
                f"({owner.get('reason', 'see its owner record')}); move or delete it"
            )
        elif not isinstance(pid, int) or where != host or _alive(pid, owner.get("process_start")):
            notice(
                f"note: {p} is the partial output of process {pid} on {where}, which may still be "
                "running (left alone; delete it if that run is gone)"
            )
        else:
            shutil.rmtree(p, ignore_errors=True)
            if not p.exists():
                continue
            notice(f"note: could not remove the stale partial output {p}")
        left.append(p)
    return left


# ------------------------------------------------------------------------------ staging
def staging_dir(out: str | Path, notice: Callable[[str], None] = _notice) -> Path:
    """A fresh hidden directory beside ``out`` (same file system: the final rename is atomic),
    with its owner record; stale ones of killed runs are removed first."""
    out = Path(out).absolute()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirError(f"{out}: cannot create {out.parent} ({exc.strerror or exc})") from None
    clean_stale_partials(out, notice)
    path = out.with_name(f".{out.name}{PARTIAL_TAG}{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        path.mkdir()
        (path / OWNER_FILE).write_text(json.dumps(_owner_record()) + "\n")
    except OSError as exc:
        shutil.rmtree(path, ignore_errors=True)
        raise OutputDirError(f"{out}: cannot write in {out.parent} ({exc.strerror or exc})") from None
    return path


def _keep(staging: Path, reason: str) -> None:
    """Mark ``staging`` as finished results to keep (the stale-directory cleaner leaves it)."""
    with contextlib.suppress(OSError):
        (staging / OWNER_FILE).write_text(json.dumps({**_owner_record(), "kept": True, "reason": reason}) + "\n")


def publish_dir(staging: Path, out: str | Path, overwrite: bool) -> None:
    """Move the finished ``staging`` directory onto ``out`` (replacing it if ``overwrite``). If
    that fails the results stay in ``staging`` (marked as kept) and ``OutputDirError`` says where."""
    out = Path(out).absolute()
    try:
        check_output_dir(out, overwrite)  # the directory may have changed while the run went on
        (staging / OWNER_FILE).unlink(missing_ok=True)
        if out.exists():
            old = out.with_name(f".{out.name}.old-{uuid.uuid4().hex[:8]}")
            os.rename(out, old)
            try:
                os.rename(staging, out)
            except BaseException:
                os.rename(old, out)
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(staging, out)
    except OSError as exc:
        reason = str(exc) if isinstance(exc, OutputDirError) or not exc.strerror else exc.strerror
        _keep(staging, reason)
        raise OutputDirError(
            f"{out}: the finished results could not be moved there ({reason}); they are kept in {staging}"
        ) from None


@contextlib.contextmanager
def atomic_output_dir(
    out: str | Path, overwrite: bool = False, notice: Callable[[str], None] = _notice
) -> Iterator[Path]:
    """``with atomic_output_dir(DIR, overwrite) as staging:`` write into ``staging``; on leaving
    the block it becomes ``DIR`` (or, if that fails, is kept and named in the error); an exception
    or interruption inside the block removes it. ``out`` is checked before the block runs."""
    check_output_dir(out, overwrite)
    staging = staging_dir(out, notice)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    publish_dir(staging, out, overwrite)
