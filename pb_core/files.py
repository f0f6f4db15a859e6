"""Atomic file writing: a file is written under a temporary name beside its target, then
renamed into place, so a crash never leaves half a file and a reader never sees one.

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
