"""Where the shipped configuration files and data live.

In a source checkout (or an editable install) they are the repository's top-level
``configs/`` and ``data/``; a regular install carries copies inside the package
(``exo_env/_shipped/``, put there by ``setup.py``).
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _shipped(name: str) -> Path:
    checkout = _PACKAGE.parent / name
    return checkout if checkout.is_dir() else _PACKAGE / "_shipped" / name


CONFIG_DIR = _shipped("configs")
DATA_DIR = _shipped("data")
