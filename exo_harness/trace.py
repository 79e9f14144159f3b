"""Recording a run: one row per control step with every ``info`` value, written as CSV."""

from __future__ import annotations

import contextlib
import csv
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, TextIO

import numpy as np


def flatten_info(info: dict[str, Any]) -> dict[str, float]:
    """``info`` as flat columns: scalars under their key, vectors as ``key_0 … key_n``."""
    row: dict[str, float] = {}
    for key, value in info.items():
        if isinstance(value, str):
            continue
        arr = np.asarray(value)
        if arr.ndim == 0:
            row[key] = arr.item()
        else:
            for i, v in enumerate(arr.ravel()):
                row[f"{key}_{i}"] = v.item()
    return row


class TraceRecorder:
    """Collects flattened ``info`` rows; ``columns()`` gives arrays, ``write_csv`` a file."""

    def __init__(self) -> None:
        self.rows: list[dict[str, float]] = []

    def add(self, info: dict[str, Any]) -> None:
        self.rows.append(flatten_info(info))

    def columns(self) -> dict[str, np.ndarray]:
        if not self.rows:
            return {}
        return {k: np.array([r[k] for r in self.rows]) for k in self.rows[0]}

    def write_csv(self, path: str | Path) -> Path:
        return write_csv_atomic(path, list(self.rows[0]) if self.rows else [], (r.values() for r in self.rows))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _atomic_file(path: Path, newline: str | None = None) -> Iterator[TextIO]:
    """A text file written at a temporary name beside ``path`` and renamed onto it when the
    block completes (no half-written file); it gets the permissions of a plainly created file
    (0666 less the umask), not the temporary file's private 0600."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "w", newline=newline) as f:
            yield f
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv_atomic(path: str | Path, header: list[str], rows: Iterable[Iterable[Any]]) -> Path:
    """Write a CSV through a temporary file and an atomic rename (no half-written file)."""
    path = Path(path)
    with _atomic_file(path, newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.9g}" if isinstance(v, float) else v for v in r])
    return path


def write_text_atomic(path: str | Path, text: str) -> Path:
    path = Path(path)
    with _atomic_file(path) as f:
        f.write(text)
    return path


def read_trace_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a trace CSV as float arrays."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    return {k: data[:, i] for i, k in enumerate(header)}
