"""A study's output folder as a run of one command: :func:`open_study_folder`.

A study (``robustness``, ``tune``, ``self-tune``) writes its reports and figures into
``--out`` and keeps one record per run in subfolders (``runs/``), so that rerunning it
resumes. The folder is this command's only when everything in it is:

- a folder that holds a file the command did not write (a user's ``report.md``, another
  command's outputs), a changed file, or a symlink, FIFO or device where an output goes,
  is refused before anything runs (a one-line ``ValueError`` naming the files);
- the command's own records are resumed; the files it wrote are listed, with their
  SHA-256, in the manifest :data:`MANIFEST`, which it writes before the study starts
  (marked incomplete) and again when it ends (:meth:`StudyFolder.publish`); after an
  interrupted invocation (an incomplete manifest) its own file names are accepted as they
  are, since it may have been writing them;
- an output of an earlier invocation that this one did not write again (a figure of an
  imperfection no longer swept) is removed when the study ends, so a rerun never leaves
  stale files beside the new ones.

A folder written before manifests existed is accepted when it holds nothing but the
command's own file names and a sign that the command wrote them: its records, or its
summary file (``tuning.json``, ``self_tuning.json``).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path

from drake_osprey.io.atomic import _describe, _existing_folder, write_text

__all__ = ["MANIFEST", "STUDIES", "StudyFolder", "open_study", "open_study_folder"]

#: the manifest of a study folder: the command and the files it wrote (name -> SHA-256)
MANIFEST = ".drake-osprey-study.json"

#: what a record folder may hold: records, and the temporary file of an interrupted write
_RECORD = re.compile(r"^(?:[^.][^/]*\.json|\..+\.tmp)$")

#: at most this many file names are quoted in a refusal
_SHOWN = 5


def _digest(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _signature(path: Path):
    info = os.lstat(path)
    return (info.st_ino, info.st_mtime_ns, info.st_size)


@dataclass
class StudyFolder:
    """An opened study folder (:func:`open_study_folder`); :meth:`publish` when done."""

    path: Path
    command: str
    files: re.Pattern
    folders: tuple
    previous: dict = field(default_factory=dict)  # name -> SHA-256, from the manifest
    before: dict = field(default_factory=dict)  # name -> (inode, mtime, size) at opening

    def publish(self) -> list:
        """Removes this command's earlier outputs that this invocation did not write again,
        then writes the manifest of the outputs now present; the names removed."""
        stale = []
        for name, signature in self.before.items():
            path = self.path / name
            if os.path.lexists(path) and _signature(path) == signature:
                path.unlink()
                stale.append(name)
        self._write_manifest(self._outputs(), complete=True)
        return stale

    def _outputs(self) -> dict:
        found = {}
        for entry in os.scandir(self.path):
            if self.files.match(entry.name) and entry.is_file(follow_symlinks=False):
                found[entry.name] = _digest(Path(entry.path))
        return dict(sorted(found.items()))

    def _write_manifest(self, files: dict, complete: bool = False) -> None:
        data = {"command": self.command, "complete": complete, "files": files}
        write_text(self.path / MANIFEST, json.dumps(data, indent=1) + "\n")


def _read_manifest(path: Path, where: str) -> dict | None:
    target = path / MANIFEST
    if not os.path.lexists(target):
        return None
    mode = os.lstat(target).st_mode
    if not stat.S_ISREG(mode):
        raise ValueError(f"{where}: {MANIFEST} is {_describe(mode)}")
    try:
        data = json.loads(target.read_text(encoding="utf-8"))
        command, files = data["command"], dict(data["files"])
    except (ValueError, KeyError, TypeError, UnicodeDecodeError):
        raise ValueError(f"{where}: {MANIFEST} is not a study manifest") from None
    complete = bool(data.get("complete", True))
    files = {str(k): str(v) for k, v in files.items()}
    return {"command": str(command), "complete": complete, "files": files}


def _record_folder_problems(path: Path) -> list:
    mode = os.lstat(path).st_mode
    if not stat.S_ISDIR(mode):
        return [f"{path.name} ({_describe(mode)})"]
    return [
        f"{path.name}/{entry.name}"
        for entry in os.scandir(path)
        if not (_RECORD.match(entry.name) and entry.is_file(follow_symlinks=False))
    ]


def open_study_folder(
    path,
    command: str,
    files: str,
    folders: tuple = ("runs",),
    label: str = "--out",
    marker: str | None = None,
) -> StudyFolder:
    """Checks ``path`` for the study ``command`` (module docstring) and marks it as this
    command's (created when missing); ``files``: a regular expression of the names of the
    outputs it writes at the top level, ``folders``: its record subfolders, ``marker``: its
    summary file (a folder without a manifest that holds it was written by the command).
    One-line ValueError when the folder is not this command's."""
    path = Path(path)
    where = f"{label} {path}"
    own = re.compile(files)
    if not _existing_folder(path, where, " (a study folder is resumed, never replaced)"):
        folder = StudyFolder(path, command, own, tuple(folders))
        path.mkdir(parents=True, exist_ok=True)
        folder._write_manifest({})
        return folder
    resolved, cwd = path.resolve(), Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise ValueError(f"{where}: is the current folder or one of its parents")
    manifest = _read_manifest(path, where)
    if manifest is not None and manifest["command"] != command:
        raise ValueError(
            f"{where}: holds the outputs of {manifest['command']}, not of {command}; "
            "use another folder"
        )
    foreign, changed, records = [], [], False
    before = {}
    strict = manifest is not None and manifest["complete"]
    for entry in sorted(os.scandir(path), key=lambda e: e.name):
        name = entry.name
        if name == MANIFEST:
            continue
        if name in folders:
            foreign += _record_folder_problems(Path(entry.path))
            records = True
        elif own.match(name) and entry.is_file(follow_symlinks=False):
            if strict and name not in manifest["files"]:
                foreign.append(name)
            elif strict and _digest(Path(entry.path)) != manifest["files"][name]:
                changed.append(name)
            else:
                before[name] = _signature(Path(entry.path))
        elif own.match(name):
            mode = os.lstat(entry.path).st_mode
            foreign.append(f"{name} ({_describe(mode)})")
        else:
            foreign.append(name)
    if manifest is None and before and not records and marker not in before:
        # no sign that this command wrote them: they may be the user's
        foreign += sorted(before)
    if foreign or changed:
        names = foreign + [f"{name} (changed since {command} wrote it)" for name in changed]
        more = f" and {len(names) - _SHOWN} more" if len(names) > _SHOWN else ""
        shown = ", ".join(names[:_SHOWN]) + more
        raise ValueError(
            f"{where}: holds files {command} did not write: {shown}; use a new folder "
            "(nothing was changed)"
        )
    previous = {} if manifest is None else manifest["files"]
    folder = StudyFolder(path, command, own, tuple(folders), previous, before)
    folder._write_manifest({k: v for k, v in previous.items() if k in before})
    return folder


#: the top-level outputs of each study command (regular expressions of file names) and
#: its record folders
ROBUSTNESS_FILES = (
    r"^(?:envelope\.csv|envelope\.md|report\.md|maps\.csv|"
    r"curves_[A-Za-z0-9_]+\.png|map_[A-Za-z0-9_]+\.png)$"
)
TUNE_FILES = (
    r"^(?:objective_history\.png|tuned_gains\.yaml|tuned_scenario\.yaml|tuning\.md|tuning\.json)$"
)
SELF_TUNE_FILES = (
    r"^(?:gains\.png|self_tuning\.md|tuned_gains\.yaml|tuned_scenario\.yaml|self_tuning\.json|"
    r"self_tuning_partial\.json)$"
)
STUDIES = {
    "robustness": (ROBUSTNESS_FILES, ("runs",), None),
    "tune": (TUNE_FILES, ("evaluations", "validation"), "tuning.json"),
    "self-tune": (SELF_TUNE_FILES, (), "self_tuning.json"),
}


def open_study(path, command: str, label: str = "--out") -> StudyFolder:
    """:func:`open_study_folder` with ``command``'s outputs (:data:`STUDIES`)."""
    files, folders, marker = STUDIES[command]
    return open_study_folder(path, f"drake-osprey {command}", files, folders, label, marker)
