"""The files a scene names, checked before anything reads them.

A `.mat` file is untrusted (an editor analyses whatever is opened, a build
runs on whatever it is given), so the environment's file (`environment:
"sky.hdr"`) is looked at with `stat` only: it must have a suffix matc reads,
exist, be a regular file (not a folder, a device, a pipe or a socket: reading
one of those could hang or never end), be readable, and lie, symlinks
resolved, under the folder of the file that names it or of the main file (the
project). Only then does the build read it (matc.environment). E068 otherwise,
with the closest file of a known suffix in that folder as "did you mean". A
scene's mesh file (`mesh = "model.glb"`) is held to the same place and kind
(E060 at the setting) before matc.variants reads it.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Sequence
from dataclasses import dataclass

from matc.diagnostics import did_you_mean


@dataclass(frozen=True)
class FileProblem:
    message: str
    note: str
    suggestion: str | None = None  # a file name as it would be written


def _inside(path: str, folders: Sequence[str]) -> bool:
    real = os.path.realpath(path)
    for folder in folders:
        root = os.path.realpath(folder)
        if real == root or real.startswith(root.rstrip(os.sep) + os.sep):
            return True
    return False


def _closest(written: str, full: str, suffixes: Sequence[str]) -> str | None:
    """The file beside where `written` points whose name is closest, written
    as the user would (the same folder part)."""
    folder = os.path.dirname(full) or "."
    try:
        names = [n for n in os.listdir(folder) if os.path.splitext(n)[1].lower() in suffixes]
    except OSError:
        return None
    found = did_you_mean(os.path.basename(written), names)
    if found is None:
        return None
    return os.path.join(os.path.dirname(written), found) if os.path.dirname(written) else found


def environment_file_problem(
    written: str, base: str | None, project: Sequence[str], suffixes: Sequence[str]
) -> FileProblem | None:
    """What is wrong with the environment file `written` (relative to `base`,
    the naming file's folder) before it may be read, or None. `project`: the
    folders it may lie under; `suffixes`: the formats matc reads."""
    kinds = ", ".join(suffixes)
    if os.path.splitext(written)[1].lower() not in suffixes:
        return FileProblem(
            f"'{written}' is not an environment file matc reads",
            f"environment files: {kinds} (equirectangular, linear)",
        )
    full = os.path.join(base or "", written)
    found = _placed(written, full, project, f"environment files: {kinds}")
    if found is not None:
        return found
    try:
        mode = os.stat(full).st_mode
    except FileNotFoundError:
        return FileProblem(
            f"no environment file '{written}'",
            "a path is relative to the folder of the .mat file that names it",
            _closest(written, full, suffixes),
        )
    except OSError as error:
        return FileProblem(f"cannot read the environment file '{written}'", str(error.strerror))
    if stat.S_ISDIR(mode):
        return FileProblem(
            f"'{written}' is a folder, not an environment file", f"environment files: {kinds}"
        )
    if not os.access(full, os.R_OK):
        return FileProblem(f"cannot read the environment file '{written}'", "permission denied")
    return None


def mesh_file_problem(written: str, base: str | None, project: Sequence[str]) -> FileProblem | None:
    """What must stop a scene's mesh file (`mesh = "model.glb"`) from being read
    at all: outside the project, or not a regular file (a pipe or a device,
    which could hang the build). A missing file, a folder or an unknown format
    are the mesh reader's own E060/E061 (matc.preview.mesh_files)."""
    full = os.path.join(base or "", written)
    return _placed(written, full, project, "a mesh file is a regular file")


def _placed(written: str, full: str, project: Sequence[str], kinds: str) -> FileProblem | None:
    """Outside the project's folders (symlinks resolved), or there and neither
    a regular file nor a folder nor missing (a device, a pipe, a socket)."""
    folders = [f for f in project if f] or ["."]
    if not _inside(full, folders):
        return FileProblem(
            f"'{written}' lies outside the project: a .mat file reads only files under "
            "its own folder or the main file's",
            "symlinks are followed before the check; copy the file into the project",
        )
    try:
        mode = os.stat(full).st_mode
    except OSError:
        return None  # missing or unreadable: the caller says so
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        return FileProblem(
            f"'{written}' is not a regular file (a device, a pipe or a socket)",
            kinds,
        )
    return None
