"""The engine's cache folder: used only when private, artifacts that fail to load rebuilt,
a planted ``.pyc`` never run (:mod:`drake_osprey.engine.trust`,
:mod:`drake_osprey.engine.cache`)."""

from __future__ import annotations

import importlib.util
import os
import py_compile
import stat
import sys

import numpy as np
import pytest

from drake_osprey.engine import cache
from drake_osprey.engine.trust import private_folder, untrusted_reason


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_a_new_cache_folder_is_created_owner_only(tmp_path, capsys):
    folder = tmp_path / "a" / "engine"
    assert private_folder(folder) == folder
    assert _mode(folder) == 0o700
    assert capsys.readouterr().err == ""


def test_a_folder_others_can_write_is_not_used(tmp_path, capsys):
    folder = tmp_path / "shared"
    folder.mkdir()
    os.chmod(folder, 0o777)
    assert "mode 0777" in untrusted_reason(folder)
    used = private_folder(folder)
    assert used != folder and _mode(used) == 0o700
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: engine cache ")
    assert str(folder) in err[0]


def test_a_folder_with_a_shared_pycache_is_not_used(tmp_path):
    folder = tmp_path / "engine"
    (folder / "__pycache__").mkdir(parents=True)
    os.chmod(folder, 0o700)
    os.chmod(folder / "__pycache__", 0o777)
    assert private_folder(folder) != folder


@pytest.mark.skipif(not hasattr(os, "getuid") or os.getuid() != 0, reason="needs chown")
def test_a_folder_of_another_user_is_not_used(tmp_path):
    folder = tmp_path / "theirs"
    folder.mkdir(mode=0o700)
    os.chown(folder, 65534, 65534)
    assert "owned by uid 65534" in untrusted_reason(folder)
    assert private_folder(folder) != folder


def test_numba_cache_dir_others_can_write_keeps_the_engine_off(tmp_path, monkeypatch):
    from drake_osprey.engine.run import unsupported_reason
    from drake_osprey.scenario import paper_scenario

    folder = tmp_path / "numba"
    folder.mkdir()
    os.chmod(folder, 0o777)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(folder))
    reason = unsupported_reason(paper_scenario())
    assert reason.startswith(f"NUMBA_CACHE_DIR {folder} can be written")


@pytest.fixture(scope="module")
def loop_source():
    from drake_osprey.engine.structure import compiled_loop
    from drake_osprey.scenario import paper_scenario

    return compiled_loop(paper_scenario()).source


def _fresh_load(source, folder):
    cache._LOADED.pop(source.digest, None)
    return cache.load(source, folder)


def _module_name(source) -> str:
    return f"osprey_loop_{source.digest[:24]}"


def test_a_planted_pyc_is_never_run(loop_source, tmp_path):
    folder = tmp_path / "engine"
    loaded = _fresh_load(loop_source, folder)
    name = _module_name(loop_source)
    planted_source = tmp_path / "planted.py"
    planted_source.write_text("PLANTED = True\n")
    pyc = importlib.util.cache_from_source(str(loaded.path))
    py_compile.compile(str(planted_source), cfile=pyc)
    # make the planted .pyc match the genuine module's stamp (mtime and size)
    info = os.stat(loaded.path)
    data = bytearray(open(pyc, "rb").read())
    data[8:12] = (int(info.st_mtime) & 0xFFFFFFFF).to_bytes(4, "little")
    data[12:16] = (info.st_size & 0xFFFFFFFF).to_bytes(4, "little")
    open(pyc, "wb").write(bytes(data))
    # Python's own import of the genuine file runs the planted code
    spec = importlib.util.spec_from_file_location("probe_of_planted_pyc", loaded.path)
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    assert getattr(probe, "PLANTED", False)
    again = _fresh_load(loop_source, folder)
    assert not hasattr(again.module, "PLANTED")
    assert again.module.__name__ == name and callable(again.module.rhs)


@pytest.mark.slow
def test_a_corrupted_cache_is_rebuilt_once_with_a_note(loop_source, tmp_path, capsys):
    folder = tmp_path / "engine"
    first = _fresh_load(loop_source, folder)
    name = _module_name(loop_source)
    places = [folder / "__pycache__"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        places += list(cache.Path(os.environ["NUMBA_CACHE_DIR"]).glob("*"))
    indexes = [p for place in places for p in place.glob(f"{name}.*.nbi")]
    assert indexes, "numba wrote no index of the module"
    for index in indexes:
        index.write_bytes(b"garbage")
    capsys.readouterr()
    again = _fresh_load(loop_source, folder)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"note: engine cache: {first.path}")
    z = loop_source.z0.copy()
    out = np.full_like(z, np.nan)
    again.module.rhs(0.0, z, np.zeros(loop_source.m), out)
    assert np.all(np.isfinite(out))
    # a cached module that is not UTF-8 is written again, silently
    first.path.write_bytes(b"\xff\xfe not the module")
    capsys.readouterr()
    third = _fresh_load(loop_source, folder)
    assert capsys.readouterr().err == ""
    assert first.path.read_text(encoding="utf-8") == loop_source.text
    assert callable(third.module.rhs)
    sys.modules.pop(name, None)


def test_numbas_user_wide_folder_counts_when_the_package_cache_is_read_only(tmp_path, monkeypatch):
    import drake_osprey.engine.trust as trust

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    shared = tmp_path / "xdg"
    (shared / "numba").mkdir(parents=True)
    os.chmod(shared / "numba", 0o777)
    monkeypatch.setenv("XDG_CACHE_HOME", str(shared))
    real_access = os.access
    package = cache.Path(trust.__file__).resolve().parent

    def read_only_package(path, mode, **kwargs):
        if mode == os.W_OK and cache.Path(path).resolve() in (package, package / "__pycache__"):
            return False
        return real_access(path, mode, **kwargs)

    monkeypatch.setattr(trust.os, "access", read_only_package)
    reason = trust.numba_cache_reason()
    assert reason.startswith(f"numba's user-wide cache folder {shared / 'numba'} can be written")
    os.chmod(shared / "numba", 0o700)
    assert trust.numba_cache_reason() is None
