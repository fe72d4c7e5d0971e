"""Writing results: atomic CSV and JSON (temporary file + rename, so nothing is half-written)."""
from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd


def _jsonable(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return None if not math.isfinite(o) else float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (set, tuple)):
        return list(o)
    return str(o)


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def write_all(fd: int, data: bytes, writer=os.write) -> None:
    """Write every byte of ``data`` to ``fd`` through ``writer`` (``os.write``'s signature: the
    case store passes its own write boundary, which tests replace to fill the disk)."""
    view = memoryview(data)
    while view:
        view = view[writer(fd, view):]


def atomic_write_bytes(path: Path, data: bytes, writer=os.write) -> None:
    """Write to a temporary file in the same folder, fsync, then rename over ``path``; on any
    failure (a full disk included) the temporary file is removed and ``path`` is untouched."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        try:
            write_all(fd, data, writer)
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def json_bytes(obj) -> bytes:
    """The suite's JSON text of ``obj`` (sorted keys, indented, numpy values converted)."""
    return (json.dumps(obj, indent=2, sort_keys=True, default=_jsonable) + "\n").encode()


def write_json(path: Path, obj) -> None:
    atomic_write_bytes(path, json_bytes(obj))


def write_csv(path: Path, rows: list[dict] | pd.DataFrame) -> pd.DataFrame:
    df = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(rows)
    # shortest repr that round-trips: the CSV holds the exact float64 values
    atomic_write_text(path, df.to_csv(index=False))
    return df
