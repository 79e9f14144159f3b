"""Recording a run: one row per control step with every ``info`` value, written as CSV."""

from __future__ import annotations

import csv
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable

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


def write_csv_atomic(path: str | Path, header: list[str], rows: Iterable[Iterable[Any]]) -> Path:
    """Write a CSV through a temporary file and an atomic rename (no half-written file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for r in rows:
                w.writerow([f"{v:.9g}" if isinstance(v, float) else v for v in r])
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: str | Path, text: str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_trace_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a trace CSV as float arrays."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    return {k: data[:, i] for i, k in enumerate(header)}
