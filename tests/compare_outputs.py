"""Reading the files of an ``exo compare`` output directory (shared by the comparison tests)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any


def read_summary(out: Path) -> list[dict[str, Any]]:
    """``summary.json``: one record per run."""
    return json.loads((Path(out) / "summary.json").read_text())


def read_aggregate(out: Path) -> dict[str, Any]:
    """``aggregate.json``: units, settings and the per-group statistics."""
    return json.loads((Path(out) / "aggregate.json").read_text())


def read_summary_csv(out: Path) -> list[dict[str, str]]:
    """``summary.csv`` as one dict per row."""
    with open(Path(out) / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


COMPARE_FILES = {"summary.md", "summary.csv", "summary.json", "aggregate.json", "traces", "figures"}
