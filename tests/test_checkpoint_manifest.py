"""Signed checkpoint manifests: a file is loaded only if this account's key signed its hash."""

from __future__ import annotations

import hashlib
import json
import stat

import pytest

from agents import manifest as M


@pytest.fixture
def key(tmp_path, monkeypatch):
    path = tmp_path / "keys" / "checkpoint.key"
    monkeypatch.setenv(M.KEY_ENV, str(path))
    return path


def _checkpoint(tmp_path):
    d = tmp_path / "ckpt"
    d.mkdir()
    zip_path, pkl_path = d / "step_000000000128.zip", d / "step_000000000128.pkl"
    zip_path.write_bytes(b"model bytes")
    pkl_path.write_bytes(b"statistics bytes")
    return d, zip_path, pkl_path, M.manifest_path(d / "step_000000000128")


def test_manifest_lists_sha256_and_verifies(tmp_path, key):
    _, z, p, man = _checkpoint(tmp_path)
    M.write_manifest(man, [z, p])
    assert man.name == "step_000000000128.manifest.json"
    data = json.loads(man.read_text())
    # the hashes are those of hashlib on the bytes (independent of the module's chunked reader)
    assert data["files"] == {
        z.name: hashlib.sha256(b"model bytes").hexdigest(),
        p.name: hashlib.sha256(b"statistics bytes").hexdigest(),
    }
    assert stat.S_IMODE(key.stat().st_mode) == 0o600 and len(key.read_text().strip()) == 64
    M.verify_manifest(man, [z, p])
    assert M.read_verified(man, [z, p]) == {z.name: b"model bytes", p.name: b"statistics bytes"}


def test_altered_file_is_refused_by_name(tmp_path, key):
    _, z, p, man = _checkpoint(tmp_path)
    M.write_manifest(man, [z, p])
    p.write_bytes(b"statistics bytez")
    with pytest.raises(M.UntrustedFileError, match=rf"{p.name}: SHA-256 differs"):
        M.read_verified(man, [z, p])


def test_forged_manifest_with_correct_hashes_is_refused(tmp_path, key):
    """Whoever crafts a run directory can write the right hashes, but not the signature."""
    _, z, p, man = _checkpoint(tmp_path)
    M.write_manifest(man, [z, p])
    z.write_bytes(b"crafted model")
    data = json.loads(man.read_text())
    data["files"][z.name] = hashlib.sha256(b"crafted model").hexdigest()
    man.write_text(json.dumps(data))
    with pytest.raises(M.UntrustedFileError, match="not signed with this account's checkpoint key"):
        M.verify_manifest(man, [z, p])


def test_other_accounts_missing_and_unlisted_are_refused(tmp_path, key, monkeypatch):
    _, z, p, man = _checkpoint(tmp_path)
    with pytest.raises(M.UntrustedFileError, match=r"manifest.json: missing"):
        M.verify_manifest(man, [z, p])  # an older version's checkpoint, or a directory from elsewhere
    M.write_manifest(man, [z])
    with pytest.raises(M.UntrustedFileError, match=rf"{p.name}: not listed"):
        M.verify_manifest(man, [z, p])
    man.write_text("{not json")
    with pytest.raises(M.UntrustedFileError, match="not a checkpoint manifest"):
        M.verify_manifest(man, [z])
    M.write_manifest(man, [z, p])
    monkeypatch.setenv(M.KEY_ENV, str(tmp_path / "another-account.key"))
    with pytest.raises(M.UntrustedFileError, match="no checkpoint key"):
        M.verify_manifest(man, [z, p])
    M.load_key(create=True)  # another account's own key signs differently
    with pytest.raises(M.UntrustedFileError, match="not signed"):
        M.verify_manifest(man, [z, p])
