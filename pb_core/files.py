"""Atomic file writing: a file is written under a temporary name beside its target, then
renamed into place, so a crash never leaves half a file and a reader never sees one.
:func:`check_output_path` checks a command's output path before the command does any
work, so that nothing is lost to a path that cannot be written.

The temporary file of :func:`tempfile.mkstemp` is created with mode 0600; the finished
file gets the mode a plain ``open`` would have given it (0666 minus the process's
umask), so that results are readable by the group as usual.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output_path(path: str | os.PathLike, *, overwrite: bool) -> Path:
    """``path`` as a ``Path``, if a file can be written there: its directory exists (no
    directory is created, and none of its parents is a file), a file can be created in
    it, and ``path`` is not a directory, nor an existing file unless ``overwrite``. Else
    one ``ValueError`` line naming the path and what is wrong; nothing is left behind."""
    target = Path(path)
    where = f"invalid output path {str(path)!r}:"
    for folder in (target.parent, *target.parent.parents):
        if folder.exists():
            if not folder.is_dir():
                raise ValueError(f"{where} '{folder}' is a file, not a directory")
            if folder != target.parent:
                raise ValueError(f"{where} its directory '{target.parent}' does not exist")
            break
    if target.is_dir():
        raise ValueError(f"{where} it is a directory: expected a file name")
    if target.exists() and not overwrite:
        raise ValueError(f"{where} the file exists (pass --overwrite to replace it)")
    try:
        tempfile.TemporaryFile(dir=target.parent).close()
    except OSError as error:
        raise ValueError(
            f"{where} cannot create a file in '{target.parent}' ({error.strerror})"
        ) from None
    return target


def write_atomically(path: str | os.PathLike, write: Callable[[IO[bytes]], None]) -> None:
    """Call ``write(stream)`` on a temporary binary file, then rename it to ``path``."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=".tmp"
    )
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, target)
    except BaseException:
        os.unlink(temporary)
        raise


def write_json_atomically(path: str | os.PathLike, document: Any) -> None:
    """Write ``document`` as JSON to ``path`` atomically."""
    write_atomically(path, lambda stream: stream.write(json.dumps(document).encode()))
