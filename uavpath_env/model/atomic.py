"""Atomic file writes: write a temporary file in the same folder, then rename.

A reader (or a crash) never sees a half-written result, checkpoint or picture.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "atomic_save",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_output_dir",
    "prepare_output_dir",
]


def atomic_save(path: str | os.PathLike[str], save: Callable[[str], None]) -> Path:
    """Call ``save(tmp_path)`` on a temporary path beside ``path``, then rename it to ``path``.

    The temporary name keeps ``path``'s suffix (some writers add a missing one).
    The temporary file is removed if ``save`` fails.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.stem}.", suffix=p.suffix or ".tmp", dir=p.parent)
    os.close(fd)
    try:
        save(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return p


def atomic_write(path: str | os.PathLike[str], writer: Callable[[BinaryIO], object]) -> Path:
    """Call ``writer(file)`` on a temporary binary file, then rename it to ``path``."""

    def save(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            writer(fh)

    return atomic_save(path, save)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    return atomic_write(path, lambda fh: fh.write(data))


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def check_output_dir(path: str | os.PathLike[str], field: str = "out") -> Path:
    """Check, writing nothing, that ``path`` can be an output folder.

    ``ValueError`` naming ``field`` if ``path`` is an existing file, lies
    under a file, or its nearest existing folder is not writable.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{field}: {p} is an existing file, not a folder")
    anc = p.absolute()
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise ValueError(f"{field}: cannot create {p}: {anc} is a file, not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise ValueError(f"{field}: cannot write to {p}: {anc} is not writable")
    return p


def prepare_output_dir(path: str | os.PathLike[str], field: str = "out") -> Path:
    """Create the output folder ``path`` and check that a file can be written in it.

    ``ValueError`` naming ``field`` (not a traceback) where it cannot: an
    existing file, a read-only or unwritable place.
    """
    p = check_output_dir(path, field)
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test.", dir=p)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{field}: cannot write to {p}: {exc.strerror or exc}") from exc
    return p
