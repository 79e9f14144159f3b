"""Configuration files a gait cycle's sidecar names (``leg_params``, ``contact_params``).

A value is a configuration name in ``configs/SUBDIR/`` or a path to a YAML file; a relative path
resolves against the sidecar's folder, so a gait folder works from any current directory and
can be moved as a whole.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from exo_env.params import ConfigError
from exo_env.paths import CONFIG_DIR


def sidecar_config(cycle: Any, key: str, subdir: str) -> str | Path | None:
    """The configuration the sidecar key ``key`` of ``cycle`` names: the shipped name (a
    ``str``), a ``Path`` (relative ones joined to ``cycle.folder``), or None without the key.
    A value that is not a non-empty string is a ``ConfigError`` naming the sidecar and the key;
    whether the file exists is left to the loader."""
    value = cycle.meta.get(key)
    if value is None:
        return None
    if not isinstance(value, str) or not value.strip():
        raise ConfigError(
            f"{cycle.name}.json: sidecar key '{key}' must be a configuration name (configs/{subdir}/) or a path "
            f"to a YAML file, got {value!r}"
        )
    if (CONFIG_DIR / subdir / f"{value}.yaml").is_file():
        return value
    path = Path(value)
    folder = getattr(cycle, "folder", None)
    return path if path.is_absolute() or folder is None else Path(folder) / path
