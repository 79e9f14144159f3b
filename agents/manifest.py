"""Signed manifests of the files a training run writes, checked before anything is unpickled.

Resuming a run loads SB3's own formats, which unpickle (the model zip's ``data`` holds
cloudpickled objects, ``VecNormalize`` is a pickle): a crafted run directory would run code.
So every checkpoint (and the final policy) gets a manifest, ``NAME.manifest.json``, with the
SHA-256 of each of its files and an HMAC-SHA256 of that list under a secret key of this user
account (``~/.config/exo-env/checkpoint.key``, created with mode 0600 on the first checkpoint;
``EXO_CHECKPOINT_KEY`` names another file). A plain hash list alone would not do: whoever crafts
the files can write their hashes too, but not the HMAC without the key. :func:`verify_manifest`
refuses (``UntrustedFileError`` naming the file) a file that is not listed, whose hash differs,
or a manifest that this account's key did not sign (a run from elsewhere, an older version's).
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import secrets
from collections.abc import Iterable
from pathlib import Path

KEY_ENV = "EXO_CHECKPOINT_KEY"
# what a user may load, said in the help of every command that trains or resumes (exo train ppo)
SAFETY_NOTE = (
    "Safe to load from anywhere: a policy directory (exo compare --policy DIR reads JSON and tensors, "
    "no pickle). Not safe: checkpoints unpickle, so --resume loads only checkpoints whose signed "
    "SHA-256 manifest this user account wrote (key: ~/.config/exo-env/checkpoint.key or "
    "$EXO_CHECKPOINT_KEY); never PPO.load or unpickle files from elsewhere."
)
RESUME_HELP = (
    "continue the run in --out from its latest checkpoint (only a checkpoint this user account wrote: "
    "its files must match their signed manifest)"
)
MANIFEST_FORMAT = 1
_KEY_BYTES = 32


class UntrustedFileError(ValueError):
    """A file that the project will not unpickle: not covered by a manifest this account signed."""


def key_path() -> Path:
    """The file holding this account's checkpoint key (``$EXO_CHECKPOINT_KEY``, else
    ``$XDG_CONFIG_HOME/exo-env/checkpoint.key``, else ``~/.config/exo-env/checkpoint.key``)."""
    if os.environ.get(KEY_ENV):
        return Path(os.environ[KEY_ENV]).expanduser()
    config = Path(os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config")
    return config / "exo-env" / "checkpoint.key"


def _read_key(path: Path) -> bytes:
    key = bytes.fromhex(path.read_text().strip())
    if len(key) < 16:
        raise ValueError(f"{path}: not a checkpoint key (expected {2 * _KEY_BYTES} hex digits)")
    return key


def load_key(create: bool = False) -> bytes:
    """This account's key; ``create=True`` makes one (random, mode 0600) if there is none."""
    path = key_path()
    try:
        return _read_key(path)
    except FileNotFoundError:
        if not create:
            raise UntrustedFileError(
                f"{path}: no checkpoint key, so this account wrote no checkpoint that could be trusted"
            ) from None
    except ValueError as exc:
        raise UntrustedFileError(f"{path}: unreadable checkpoint key ({exc})") from None
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    try:  # O_EXCL: two runs starting together agree on one key
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return _read_key(path)
    with os.fdopen(fd, "w") as f:
        f.write(secrets.token_hex(_KEY_BYTES) + "\n")
    return _read_key(path)


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _signature(key: bytes, files: dict[str, str]) -> str:
    text = json.dumps({"format": MANIFEST_FORMAT, "files": files}, sort_keys=True, separators=(",", ":"))
    return hmac.new(key, text.encode(), hashlib.sha256).hexdigest()


def manifest_path(stem_path: Path) -> Path:
    """``DIR/NAME.manifest.json`` for ``DIR/NAME`` (a checkpoint's stem, or the run directory's
    ``policy``)."""
    return stem_path.with_name(f"{stem_path.name}.manifest.json")


def write_manifest(path: Path, files: Iterable[Path]) -> Path:
    """Write the signed manifest ``path`` of ``files`` (in the same directory) atomically."""
    key = load_key(create=True)
    hashes = {Path(f).name: file_sha256(Path(f)) for f in files}
    data = {"format": MANIFEST_FORMAT, "files": hashes, "hmac_sha256": _signature(key, hashes)}
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2) + "\n")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_verified(path: Path, files: Iterable[Path]) -> dict[str, bytes]:
    """The contents of ``files`` by name, read once and checked against the manifest ``path``
    (as :func:`verify_manifest`): what is then unpickled is exactly what was checked."""
    files = [Path(f) for f in files]
    contents = {f.name: f.read_bytes() for f in files}
    verify_manifest(path, files, contents)
    return contents


def verify_manifest(path: Path, files: Iterable[Path], contents: dict[str, bytes] | None = None) -> None:
    """Refuse (``UntrustedFileError`` naming the file) unless the manifest ``path`` was signed
    with this account's key and lists each of ``files`` with its current SHA-256 (of
    ``contents[name]`` when given, the bytes already read)."""
    files = [Path(f) for f in files]
    what = ", ".join(f.name for f in files)
    try:
        data = json.loads(path.read_text())
        hashes, signature = data["files"], data["hmac_sha256"]
        if not isinstance(hashes, dict) or not isinstance(signature, str):
            raise TypeError("files must be an object and hmac_sha256 a string")
    except FileNotFoundError:
        raise UntrustedFileError(
            f"{path}: missing, so {what} are not loaded (they would be unpickled; only "
            "checkpoints this project wrote with a manifest are)"
        ) from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UntrustedFileError(f"{path}: not a checkpoint manifest ({exc})") from None
    expected = _signature(load_key(), {str(k): str(v) for k, v in hashes.items()})
    if not hmac.compare_digest(expected, signature):
        raise UntrustedFileError(
            f"{path}: not signed with this account's checkpoint key ({key_path()}), so "
            f"{what} are not loaded: written elsewhere or altered"
        )
    for f in files:
        if f.name not in hashes:
            raise UntrustedFileError(f"{f}: not listed in its manifest {path}; not loaded")
        actual = hashlib.sha256(contents[f.name]).hexdigest() if contents is not None else file_sha256(f)
        if not hmac.compare_digest(actual, str(hashes[f.name])):
            raise UntrustedFileError(
                f"{f}: SHA-256 differs from its manifest {path} (altered since it was written); not loaded"
            )
