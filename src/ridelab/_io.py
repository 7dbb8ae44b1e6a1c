"""Writing result files atomically: a failure never leaves a partial file."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ._errors import ParameterError

__all__ = ["atomic_write", "umask", "write_table"]

_FORMATS = (".csv", ".parquet")


def umask() -> int:
    """Return the process's file-creation mask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, write: Callable[[str], None]) -> Path:
    """Write a file through ``write(temporary_path)``, then rename it to ``path``.

    The file appears whole or not at all, with the permissions of a file created
    normally (``mkstemp`` makes it private).

    Raises
    ------
    ParameterError
        For a folder that does not exist or cannot be written, or a ``path`` that is a
        folder; nothing is written then.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ParameterError("out", f"{str(path)!r}: the folder {str(folder)!r} does not exist")
    if path.is_dir():
        raise ParameterError("out", f"{str(path)!r} is a folder; give a file name")
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise ParameterError(
            "out", f"{str(path)!r}: cannot write in {str(folder)!r} ({exc.strerror})"
        ) from None
    os.close(handle)
    try:
        write(temporary)
        os.chmod(temporary, 0o666 & ~umask())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def write_table(frame: Any, path: str | Path) -> Path:
    """Write a pandas DataFrame to CSV (full precision) or Parquet, atomically.

    Parameters
    ----------
    frame
        The table.
    path
        Target file; its suffix (``.csv`` or ``.parquet``) picks the format.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ParameterError
        For an unknown suffix, or as :func:`atomic_write`.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _FORMATS:
        raise ParameterError("out", f"{str(path)!r}: expected a .csv or .parquet file")

    def write(temporary: str) -> None:
        if suffix == ".csv":
            frame.to_csv(temporary, index=False)  # shortest round-trip repr: full precision
        else:
            frame.to_parquet(temporary, index=False)

    return atomic_write(path, write)
