"""The files a build writes: all of them or none, and the make rules of depfiles.

`write_all` stages every file under a temporary name in its own folder, checks
that each target can be replaced, and only then renames them all into place;
on any failure it removes what it staged and the folders it made, so a build
that fails leaves nothing new behind (and a file it could not write says why,
as data). `make_word` spells a path as GNU make reads it in a rule, or says why
no spelling exists.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from collections.abc import Mapping, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class WriteError:
    path: str  # the output file that could not be written
    reason: str
    errno: int | None = None


class _Refused(Exception):
    def __init__(self, error: WriteError) -> None:
        super().__init__(error.reason)
        self.error = error


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_all(files: Mapping[str, str | bytes]) -> WriteError | None:
    """Write every file, or none of them and return why (the first that failed)."""
    made: list[str] = []  # folders this call created, outermost first
    staged: list[tuple[str, str]] = []  # (temporary, target)
    done = False
    try:
        for path, data in sorted(files.items()):
            _make_folders(path, made)
            _check_target(path)
            staged.append((_stage(path, data), path))
        _rename_all(staged)
        done = True
        return None
    except _Refused as refused:
        return refused.error
    finally:
        if not done:
            _undo(staged, made)


def _fail(path: str, reason: str, number: int | None = None) -> _Refused:
    return _Refused(WriteError(path, reason, number))


def _make_folders(path: str, made: list[str]) -> None:
    """Create the file's folder and those above it that are missing, noting each."""
    folder = os.path.dirname(path) or "."
    missing: list[str] = []
    while not os.path.isdir(folder):
        if os.path.lexists(folder):
            raise _fail(path, f"'{folder}' exists and is not a folder", errno.ENOTDIR)
        missing.append(folder)
        parent = os.path.dirname(folder) or "."
        if parent == folder:
            break
        folder = parent
    for folder in reversed(missing):
        try:
            os.mkdir(folder)
        except OSError as error:
            reason = f"cannot create the folder '{folder}': {error.strerror}"
            raise _fail(path, reason, error.errno) from None
        made.append(folder)


def _check_target(path: str) -> None:
    """The target is absent, or a file (or link) a rename may replace."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as error:
        raise _fail(path, str(error.strerror), error.errno) from None
    if stat.S_ISDIR(mode):
        raise _fail(path, "a folder of that name is in the way", errno.EISDIR)
    if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
        raise _fail(path, "something that is not a regular file is in the way", errno.EEXIST)


def _stage(path: str, data: str | bytes) -> str:
    import tempfile  # (with shutil) only for a command that writes: not for check

    folder = os.path.dirname(path) or "."
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=".matc-", suffix=".tmp")
    except OSError as error:
        raise _fail(path, str(error.strerror), error.errno) from None
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data.encode() if isinstance(data, str) else data)
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes it private; outputs are not
    except OSError as error:
        _remove(temporary)
        raise _fail(path, str(error.strerror), error.errno) from None
    return temporary


def _rename_all(staged: list[tuple[str, str]]) -> None:
    """Rename each staged file over its target. The checks above leave only a
    concurrent change to make a rename fail; then the files that did not exist
    before are taken back out (a file already replaced stays replaced)."""
    renamed: list[str] = []
    for index, (temporary, path) in enumerate(staged):
        existed = os.path.lexists(path)
        try:
            os.replace(temporary, path)
        except OSError as error:
            for earlier in renamed:
                _remove(earlier)
            del staged[:index]  # the rest are still temporaries, for _undo
            raise _fail(path, str(error.strerror), error.errno) from None
        if not existed:
            renamed.append(path)
    staged.clear()


def _undo(staged: list[tuple[str, str]], made: list[str]) -> None:
    for temporary, _ in staged:
        _remove(temporary)
    for folder in reversed(made):
        with contextlib.suppress(OSError):  # not empty: something else wrote there
            os.rmdir(folder)


def _remove(path: str) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)


# ---- depfiles ----

# Characters GNU make reads specially in a rule's words, which a backslash
# makes plain (backslashes just before them are doubled, as gcc -MD does).
_BACKSLASHED = frozenset(" \t#:|*?[")
# Characters no spelling hides from make: it splits the line at them before it
# expands anything.
_IMPOSSIBLE = {
    "\n": "a line break",
    "\r": "a carriage return",
    ";": "';' (make starts a recipe there)",
    "=": "'=' (make reads a variable assignment)",
}


def make_problem(path: str) -> str | None:
    """Why `path` cannot be written in a make rule, or None when it can."""
    for char, what in _IMPOSSIBLE.items():
        if char in path:
            return f"the file name {path!r} holds {what}, which a make rule cannot express"
    if path.endswith("\\"):
        return f"the file name {path!r} ends with a backslash, which a make rule cannot express"
    if path.endswith(")") and "(" in path:
        return f"make reads {path!r} as a member of an archive"
    return None


def make_word(path: str) -> str:
    """`path` as GNU make reads it back in a rule (`make_problem` must be None)."""
    out: list[str] = []
    backslashes = 0
    for char in path:
        if char == "\\":
            backslashes += 1
            continue
        if char in _BACKSLASHED:
            out.append("\\" * (2 * backslashes + 1) + char)
        else:
            out.append("\\" * backslashes + ("$$" if char == "$" else char))
        backslashes = 0
    word = "".join(out)
    return "./" + word if word.startswith("~") else word  # not a home folder


def depfile_text(targets: Sequence[str], prerequisites: Sequence[str]) -> str:
    """A make rule, plus an empty rule per prerequisite (a deleted texture then
    rebuilds instead of breaking make, as gcc -MP does)."""
    head = " ".join(make_word(t) for t in targets)
    deps = " ".join(make_word(p) for p in prerequisites)
    lines = [f"{head}: {deps}", ""]
    lines += [f"{make_word(p)}:\n" for p in prerequisites]
    return "\n".join(lines)
