"""Atomic file writing, and the check of an output path before the work that fills it.

Writing. A file is written under a temporary name beside its target, then renamed into
place, so a crash never leaves half a file and a reader never sees one. The temporary
file is created with mode 0666, as a plain ``open`` creates a file: the kernel takes
the process's umask (and a directory's default ACL) off, so the finished file has the
mode a plain ``open`` would have given it (results readable by the group as usual).
The umask is never read: ``os.umask`` reads it only by setting it, and a file another
thread created in that moment would get the wrong mode.

Checking. A command that writes a file or a directory checks the path before it trains,
evaluates or draws anything (:func:`check_output_path`, :func:`check_output_directory`),
so a path it cannot write is one line at once, not a traceback after the work, with
the work lost. Whether a place is writable is found by a real attempt: an unnamed
temporary file created and dropped in the nearest existing directory, which also sees
a read-only mount, where permission bits say nothing (and root ignores them).
"""

from __future__ import annotations

import json
import os
import secrets
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

TEMPORARY_ATTEMPTS = 100
"""How many random temporary names are tried before giving up (as :mod:`tempfile` does)."""


def _create_temporary(target: Path) -> tuple[int, str]:
    """A new file ``.<name>.<random>.tmp`` beside ``target``, created with mode 0666."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(TEMPORARY_ATTEMPTS):
        temporary = str(target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(temporary, flags, 0o666), temporary
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {str(target)!r}")


def write_atomically(path: str | os.PathLike, write: Callable[[IO[bytes]], None]) -> None:
    """Call ``write(stream)`` on a temporary binary file, then rename it to ``path``."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = _create_temporary(target)
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
        os.replace(temporary, target)
    except BaseException:
        os.unlink(temporary)
        raise


def write_json_atomically(path: str | os.PathLike, document: Any) -> None:
    """Write ``document`` as JSON to ``path`` atomically."""
    write_atomically(path, lambda stream: stream.write(json.dumps(document).encode()))


def _check_writable(directory: Path, target: Path, name: str) -> None:
    """The nearest existing directory at or above ``directory`` takes a new file (the
    missing directories below it are created by the write of ``target``)."""
    existing = directory
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(
            f"invalid {name} {str(target)!r}: {str(existing)!r} is a file, expected a directory"
        )
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as error:
        raise ValueError(
            f"invalid {name} {str(target)!r}: cannot write in {str(existing)!r} "
            f"({error.strerror or error})"
        ) from None


def check_output_path(path: str | os.PathLike, *, overwrite: bool, name: str = "--out") -> Path:
    """``path`` as a :class:`~pathlib.Path`, once it is known that a file can be written
    there: not a directory, not an existing file unless ``overwrite``, in a writable
    directory (or one that can be created). Otherwise a one-line ValueError naming the
    option ``name``, the path and what was expected; nothing is created."""
    target = Path(path)
    try:
        if target.is_dir():
            raise ValueError(f"invalid {name} {str(target)!r}: a directory, expected a file name")
        if target.exists() and not overwrite:
            raise ValueError(
                f"invalid {name} {str(target)!r}: the file exists (pass --overwrite to replace it)"
            )
        _check_writable(target.parent, target, name)
    except OSError as error:
        raise ValueError(f"invalid {name} {str(target)!r}: {error.strerror or error}") from None
    return target


def check_output_directory(path: str | os.PathLike, *, name: str) -> Path:
    """``path`` as a :class:`~pathlib.Path`, once it is known that files can be written in
    it: an existing writable directory, or one that can be created. Otherwise a one-line
    ValueError naming the option ``name``, the path and what was expected; nothing is
    created. What a command does with the files already there is the command's rule."""
    target = Path(path)
    try:
        if target.exists() and not target.is_dir():
            raise ValueError(f"invalid {name} {str(target)!r}: a file, expected a directory")
        _check_writable(target, target, name)
    except OSError as error:
        raise ValueError(f"invalid {name} {str(target)!r}: {error.strerror or error}") from None
    return target
