"""Writing a file so that a full disk, a failed writer or a kill leaves the old file or none, never a
truncated one: the bytes go to a temporary file beside the target (same folder, so the same file system;
same suffix, so writers that choose a format by the name still do) and the temporary file is renamed
onto the target only once it is complete. Every file pawjump writes goes through :func:`atomic_path`.

A leaf of the package (layer 0 beside ``parameters``): it imports nothing of pawjump.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from pathlib import Path
from typing import Iterator


def temporary_beside(path: str | os.PathLike) -> Path:
    """A hidden, unique name in ``path``'s folder that keeps its suffix: ``.NAME.1a2b3c4d5e6f.tmp.SUFFIX``."""
    path = Path(path)
    return path.parent / f".{path.stem}.{uuid.uuid4().hex[:12]}.tmp{path.suffix}"


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s content to; on a clean exit it is renamed onto ``path``
    (``os.replace``: atomic on POSIX), on an error it is removed and the error goes on."""
    path = Path(path)
    tmp = temporary_beside(path)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str, *, encoding: str = "utf-8") -> Path:
    """``text`` into ``path`` through :func:`atomic_path`; returns the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding=encoding)
    return path
