"""Study commands refuse an --out that is not a folder, before anything runs, and leave it
as it was (a study folder is resumed, never replaced)."""

import os
import stat

import pytest

from drake_osprey.cli import main

COMMANDS = (
    ["robustness", "--quick"],
    ["tune", "--quick"],
    ["self-tune"],
    ["reproduce"],
    ["diagram"],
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
