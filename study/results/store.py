"""Atomic file writing and the study metadata in Parquet files (the shell's I/O helpers).

Every product is written to a unique temporary file beside its target, flushed to disk and
renamed: whole or not at all, and two writers never share a temporary name. The file gets the
mode the user's umask gives a new file (0644 under umask 022), as ``open`` would, not the
private 0600 of the temporary file.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import platform
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from study import __version__
from study.errors import InputError

META_KEY = b"study"
#: version of the layout of result files; written into every result's study metadata.
#: 2: study metadata carries ``schema_version`` (files without it are version 1).
SCHEMA_VERSION = 2
#: where Linux tells a process its umask (``Umask:``, Linux 4.7+)
PROC_STATUS = "/proc/self/status"


def current_umask() -> int:
    """The process's umask, read without changing it where the system tells it (Linux 4.7+:
    ``Umask:`` in /proc/self/status), so that no other thread ever sees a umask of 0; elsewhere
    set and restored at once with ``os.umask``."""
    try:
        with open(PROC_STATUS, encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def umask_mode(base: int = 0o666) -> int:
    """The mode a file (``base`` 0o666) or folder (0o777) created now gets from the umask."""
    return base & ~current_umask()


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A unique temporary path beside ``path`` to write to; renamed onto ``path`` on success.

    The temporary file keeps the target's suffix (so writers that infer a format from it, such
    as matplotlib or Pillow, still do), is given the mode of the umask (``mkstemp`` makes it
    0600) and flushed to disk before the rename, and is removed when the block raises.

    Parameters
    ----------
    path : Path
        The target file; its folder is created when missing.

    Yields
    ------
    Path
        The temporary file to write.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}")
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, umask_mode())
        _fsync(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    """Make the rename itself durable (where the platform allows a folder to be synced)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_parquet(df: pd.DataFrame, path: Path, meta: dict) -> Path:
    """Write ``df`` with ``meta`` (JSON, plus ``schema_version``) in the file metadata, atomically."""
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = {**meta, "schema_version": SCHEMA_VERSION}
    table = table.replace_schema_metadata(
        {
            **(table.schema.metadata or {}),
            META_KEY: json.dumps(meta, default=_json_default).encode(),
        }
    )
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return path


class UnreadableResult(InputError):
    """A result file that exists but cannot be read (truncated, not Parquet, no study metadata)."""


def read_meta(path: Path) -> dict:
    """The study metadata stored in a Parquet file; UnreadableResult naming the file if it has none."""
    try:
        return json.loads(pq.read_schema(path).metadata[META_KEY])
    except FileNotFoundError:
        raise
    except Exception as exc:  # pyarrow raises several kinds for a damaged file
        raise UnreadableResult(f"result file {str(path)!r} cannot be read ({_short(exc)})") from None


def read_table(path: Path, columns: list[str] | None = None) -> pd.DataFrame:
    """A Parquet file or folder of files as one DataFrame (``columns``: only those, a folder's
    partition columns among them); UnreadableResult naming the first file that cannot be read,
    never a pyarrow traceback."""
    path = Path(path)
    if not path.exists():  # before read_meta, whose FileNotFoundError would be a traceback
        raise InputError(f"result {str(path)!r} does not exist: run `make pareto` first")
    files = sorted(path.rglob("*.parquet")) if path.is_dir() else [path]
    for f in files:
        read_meta(f)
    try:
        return pd.read_parquet(path, columns=columns)
    except Exception as exc:
        raise UnreadableResult(f"result {str(path)!r} cannot be read ({_short(exc)})") from None


def _short(exc: Exception) -> str:
    return str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__


def _json_default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def write_text_atomic(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename: whole or not at all."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


@contextlib.contextmanager
def results_lock(root: Path):
    """Hold the lock of a results folder while a campaign writes into it.

    An advisory ``fcntl`` lock on ``root/.lock``: released by the system when the holder ends,
    however it ends, so a killed campaign leaves no stale lock. A second campaign on the same
    folder gets InputError at once, naming the holder (process id, host, start time).
    """
    import fcntl
    import socket
    import time

    root.mkdir(parents=True, exist_ok=True)
    path = root / ".lock"
    fh = open(path, "a+")
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise InputError(
                f"results folder {str(root)!r} is in use by {holder}; wait for it or pass --out DIR"
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
        fh.flush()
        yield path
    finally:
        fh.close()


def versions() -> dict[str, str]:
    """The versions of the study and the libraries that shape its results (file metadata)."""
    import numba
    import pymoo

    return {
        "study": __version__, "pymoo": pymoo.__version__, "numpy": np.__version__,
        "numba": numba.__version__, "pandas": pd.__version__, "pyarrow": pa.__version__,
        "python": platform.python_version(),
    }  # fmt: skip


def strict_json(v):
    """A value for strict JSON (RFC 8259 has no NaN or infinity), nested dicts and lists too: a
    value a design does not have (NaN in the tables and the Parquet files, such as the spacing
    interval of a design not accepted) as null."""
    if isinstance(v, dict):
        return {k: strict_json(w) for k, w in v.items()}
    if isinstance(v, (list, tuple)):
        return [strict_json(w) for w in v]
    return None if isinstance(v, float) and not math.isfinite(v) else v
