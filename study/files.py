"""Atomic file writing and the study metadata in Parquet files (the shell's I/O helpers).

Every product is written to a unique temporary file beside its target, flushed to disk and
renamed: whole or not at all, and two writers never share a temporary name.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

META_KEY = b"study"
#: version of the layout of result files; written into every result's study metadata.
#: 2: study metadata carries ``schema_version`` (files without it are version 1).
SCHEMA_VERSION = 2


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A unique temporary path beside ``path`` to write to; renamed onto ``path`` on success.

    The temporary file keeps the target's suffix (so writers that infer a format from it, such
    as matplotlib or Pillow, still do), is flushed to disk before the rename, and is removed
    when the block raises.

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


def read_meta(path: Path) -> dict:
    """The study metadata stored in a Parquet file."""
    return json.loads(pq.read_schema(path).metadata[META_KEY])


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
