"""Validated parameter groups and their YAML configuration files.

Every physical constant of the plant lives in a frozen dataclass declared with :func:`param`,
which records its unit, its admissible range and a one-line description. Configuration files
under ``configs/`` are plain YAML mappings of those field names; loading one rejects unknown
keys and out-of-range values with an error that names the file and the key.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml

from exo_env.checks import is_real
from exo_env.paths import CONFIG_DIR

T = TypeVar("T", bound="ParamGroup")


class ConfigError(ValueError):
    """A configuration file or mapping is invalid (names the source and the key)."""


def param(
    default: Any,
    *,
    unit: str,
    doc: str,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> Any:
    """Declare a parameter field with its unit, description and admissible range [low, high]."""
    kind = (
        "bool"
        if isinstance(default, bool)
        else "str"
        if isinstance(default, str)
        else "seq"
        if isinstance(default, tuple)
        else "num"
    )
    return dataclasses.field(
        default=default,
        metadata={"unit": unit, "doc": doc, "low": low, "high": high, "low_open": low_open, "kind": kind},
    )


def _check_value(name: str, value: Any, meta: Mapping[str, Any], source: str) -> Any:
    kind = meta.get("kind", "num")
    if kind == "str":
        if not isinstance(value, str):
            raise ConfigError(f"{source}: '{name}' must be a string, got {value!r}")
        return value
    if kind == "bool" or isinstance(value, bool):
        if not isinstance(value, bool) or kind != "bool":
            raise ConfigError(
                f"{source}: '{name}' must be {'true or false' if kind == 'bool' else 'a number'}, got {value!r}"
            )
        return value
    if kind == "seq":
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{source}: '{name}' must be a list of numbers, got {value!r}")
        item = {**meta, "kind": "num"}
        return tuple(_check_value(f"{name}[{i}]", v, item, source) for i, v in enumerate(value))
    if not is_real(value):  # not a string, bool, complex number or None
        raise ConfigError(f"{source}: '{name}' must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"{source}: '{name}' must be finite, got {value!r}")
    low, high = meta.get("low"), meta.get("high")
    unit = meta.get("unit", "")
    if low is not None and (x < low or (meta.get("low_open") and x == low)):
        op = ">" if meta.get("low_open") else ">="
        raise ConfigError(f"{source}: '{name}' = {x} {unit} is out of range (must be {op} {low})")
    if high is not None and x > high:
        raise ConfigError(f"{source}: '{name}' = {x} {unit} is out of range (must be <= {high})")
    return int(value) if isinstance(value, int) and not isinstance(value, bool) else x


@dataclasses.dataclass(frozen=True)
class ParamGroup:
    """Base class of the parameter groups: construction from mappings and YAML with validation."""

    def __post_init__(self) -> None:
        source = type(self).__name__
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            object.__setattr__(self, f.name, _check_value(f.name, value, f.metadata, source))

    @classmethod
    def from_mapping(cls: type[T], data: Mapping[str, Any] | None, source: str = "") -> T:
        """Build from a mapping; unknown keys and invalid values raise :class:`ConfigError`."""
        source = source or cls.__name__
        data = dict(data or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ConfigError(
                f"{source}: unknown key(s) {', '.join(repr(k) for k in unknown)} "
                f"for {cls.__name__}; valid keys: {', '.join(sorted(names))}"
            )
        meta = {f.name: f.metadata for f in dataclasses.fields(cls)}
        checked = {k: _check_value(k, v, meta[k], source) for k, v in data.items()}
        try:
            return cls(**checked)
        except ConfigError as exc:  # a check across fields: say which file (or mapping) it was
            if source in str(exc):
                raise
            raise ConfigError(f"{source}: {exc}") from None
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{source}: {exc}") from None

    @classmethod
    def from_yaml(cls: type[T], path: str | Path) -> T:
        """Load a YAML file holding one mapping of this group's fields."""
        return cls.from_mapping(load_yaml_mapping(path), source=str(path))

    def to_dict(self) -> dict[str, Any]:
        return {
            f.name: list(v) if isinstance(v := getattr(self, f.name), tuple) else v for f in dataclasses.fields(self)
        }

    def replace(self: T, **changes: Any) -> T:
        """A copy with some fields changed (validated like a configuration file)."""
        return type(self).from_mapping({**self.to_dict(), **changes}, source=type(self).__name__)

    @classmethod
    def describe(cls) -> list[tuple[str, Any, str, str]]:
        """(name, default, unit, description) of every field, for documentation."""
        return [
            (f.name, f.default, f.metadata.get("unit", ""), f.metadata.get("doc", "")) for f in dataclasses.fields(cls)
        ]


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, except that a key given twice in one mapping is an error (PyYAML
    keeps the last value silently, which hides a typo'd copy-and-paste)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                duplicate = key in seen
            except TypeError:  # an unhashable key: PyYAML reports it below
                continue
            if duplicate:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def read_text_utf8(path: Path, what: str = "file", error: type[ValueError] = ConfigError) -> str:
    """The text of ``path`` decoded as UTF-8; errors (unreadable, binary, another encoding) are
    ``error`` (default ``ConfigError``) naming the file."""
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{path}: {what} is not UTF-8 text (byte {exc.start}: {exc.object[exc.start : exc.start + 1]!r}); "
            "save it as UTF-8"
        ) from None
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or exc})") from None


def load_yaml_text(text: str, source: str) -> Any:
    """Parse YAML text with the duplicate-key check; errors are ``ConfigError`` naming ``source``."""
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.constructor.ConstructorError as exc:
        where = f" (line {exc.problem_mark.line + 1})" if exc.problem_mark is not None else ""
        raise ConfigError(f"{source}: {exc.problem}{where}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{source}: not valid YAML ({exc})") from None


def load_yaml_mapping(path: str | Path) -> dict[str, Any]:
    """Read a YAML file that must contain one non-empty mapping; errors name the file. An empty
    file is an error, not a silent "all defaults": the file was meant to say something."""
    if not isinstance(path, (str, Path)):
        raise ConfigError(f"expected a configuration name or a path to a YAML file, got {path!r}")
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: configuration file not found")
    data = load_yaml_text(read_text_utf8(path, "configuration file"), str(path))
    if data is None or data == {}:
        raise ConfigError(f"{path}: configuration file is empty (give at least one key, or omit the file)")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of parameter names to values")
    return data


def config_path(subdir: str, name_or_path: Any, argument: str) -> Path:
    """The YAML file of a configuration argument: ``configs/SUBDIR/NAME.yaml`` for a shipped
    name, else the path given. Anything but a string or a path, and a name that is neither, is a
    ``ConfigError`` naming the argument."""
    if not isinstance(name_or_path, (str, Path)):
        raise ConfigError(
            f"{argument}: expected a configuration name (configs/{subdir}/NAME.yaml) or a path to a YAML file, "
            f"got {name_or_path!r}"
        )
    text = str(name_or_path)
    named = CONFIG_DIR / subdir / f"{text}.yaml"
    if named.is_file():
        return named
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = ", ".join(sorted(p.stem for p in (CONFIG_DIR / subdir).glob("*.yaml"))) or "none"
    raise ConfigError(
        f"{path}: {argument} configuration file not found (not a file, nor a name in configs/{subdir}/: {shipped})"
    )


def as_array(group: ParamGroup, names: tuple[str, ...]) -> np.ndarray:
    """Pack the named fields of a group into a float64 array (for compiled kernels)."""
    return np.array([float(getattr(group, n)) for n in names], dtype=np.float64)
