"""Study commands refuse an --out that is not a folder, before anything runs, and leave it
as it was (a study folder is resumed, never replaced); the text writer every output goes
through (``io.atomic.write_text``) replaces only a regular file, leaves no temporary file
and needs nothing but the standard library."""

import ast
import os
import stat
import sys
from pathlib import Path

import pytest

from drake_osprey.cli import main
from drake_osprey.io import atomic

COMMANDS = (
    ["robustness", "--quick"],
    ["tune", "--quick"],
    ["self-tune"],
    ["reproduce"],
    ["diagram"],
    ["margins"],
)


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
@pytest.mark.parametrize("kind", ["fifo", "file", "symlink"])
def test_out_that_is_not_a_folder_is_refused(tmp_path, capsys, command, kind):
    target = tmp_path / "out"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "file":
        target.write_text("keep me")
    else:
        (tmp_path / "real").mkdir()
        target.symlink_to(tmp_path / "real")
    assert main([*command, "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --out ") and err.count("\n") == 1, err
    mode = os.lstat(target).st_mode
    expected = {"fifo": stat.S_ISFIFO, "file": stat.S_ISREG, "symlink": stat.S_ISLNK}[kind]
    assert expected(mode)
    if kind == "file":
        assert target.read_text() == "keep me"
    if kind == "symlink":
        assert not any((tmp_path / "real").iterdir())


def test_atomic_module_imports_only_the_standard_library():
    tree = ast.parse(Path(atomic.__file__).read_text(encoding="utf-8"))
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module.split(".")[0])
    assert "os" in imported and "tempfile" in imported  # the walk sees the imports
    assert imported <= set(sys.stdlib_module_names), imported - set(sys.stdlib_module_names)


def test_write_text_replaces_a_regular_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "sub" / "loop.py"
    atomic.write_text(target, "first \u00e9\n")  # creates the folder
    atomic.write_text(target, "second\n")
    assert target.read_bytes() == b"second\n"
    assert os.listdir(target.parent) == ["loop.py"]
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~_umask()


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


@pytest.mark.parametrize("kind", ["fifo", "folder", "symlink"])
def test_write_text_refuses_a_target_that_is_not_a_regular_file(tmp_path, kind):
    target = tmp_path / "out"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "folder":
        target.mkdir()
    else:
        (tmp_path / "real").write_text("keep me")
        target.symlink_to(tmp_path / "real")
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(ValueError, match=r"only a regular file is replaced"):
        atomic.write_text(target, "new")
    assert sorted(os.listdir(tmp_path)) == before  # no temporary file left either
    if kind == "symlink":
        assert (tmp_path / "real").read_text() == "keep me"


def test_write_text_failure_keeps_the_old_file_and_removes_the_temporary(tmp_path, monkeypatch):
    target = tmp_path / "summary.txt"
    target.write_text("old")

    def refuse(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", refuse)
    with pytest.raises(atomic.OutputError, match=r"summary\.txt: cannot write \(No space"):
        atomic.write_text(target, "new")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["summary.txt"]
