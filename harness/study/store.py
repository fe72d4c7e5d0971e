"""Case store: one JSON record (and optional arrays) per case, keyed by a hash of its canonical
parameters and the code version, written atomically the moment the case finishes.

A record is read back only if it parses, names its own key and has every required field; a
truncated or corrupt file is reported and treated as missing, so the case is recomputed and
never read as data. The JSON file is the completion marker: arrays (``.npz``) are written first.
"""
from __future__ import annotations

import io
import json
import os
import sys
from pathlib import Path

import numpy as np

from ..output.records import atomic_write_bytes, write_json

FORMAT = 1
REQUIRED = ("format", "key", "spec", "status", "rows", "provenance", "worker")
STATUSES = ("done", "diverged", "failed")


class CaseStore:
    """A folder of ``<key>.json`` records (+ ``<key>.npz`` arrays for cases that keep fields)."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def json_path(self, key: str) -> Path:
        return self.root / f"{key}.json"

    def npz_path(self, key: str) -> Path:
        return self.root / f"{key}.npz"

    def load(self, key: str) -> dict | None:
        """The finished record of ``key``, or None when absent, truncated or corrupt."""
        path = self.json_path(key)
        if not path.exists():
            return None
        try:
            rec = json.loads(path.read_text())
            ok = (isinstance(rec, dict) and all(k in rec for k in REQUIRED)
                  and rec["key"] == key and rec["format"] == FORMAT
                  and rec["status"] in STATUSES and isinstance(rec["rows"], list))
            if ok and rec.get("arrays"):
                with np.load(self.npz_path(key)) as z:
                    z.files  # noqa: B018  (opening validates the zip directory)
        except (OSError, ValueError, EOFError, KeyError) as exc:
            print(f"harness: case record {path} is unreadable ({exc.__class__.__name__}); "
                  "it will be recomputed", file=sys.stderr)
            return None
        if not ok:
            print(f"harness: case record {path} is incomplete or corrupt; it will be recomputed",
                  file=sys.stderr)
            return None
        return rec

    def save(self, record: dict, arrays: dict[str, np.ndarray] | None = None) -> None:
        key = record["key"]
        if arrays:
            buf = io.BytesIO()
            np.savez_compressed(buf, **arrays)
            atomic_write_bytes(self.npz_path(key), buf.getvalue())
            record = {**record, "arrays": self.npz_path(key).name}
        write_json(self.json_path(key), record)

    def arrays(self, key: str) -> dict[str, np.ndarray]:
        with np.load(self.npz_path(key)) as z:
            return {k: z[k] for k in z.files}

    def keys(self) -> list[str]:
        return sorted(p.stem for p in self.root.glob("*.json")) if self.root.exists() else []


def relpath(target: Path, start: Path) -> str:
    return os.path.relpath(Path(target).resolve(), Path(start).resolve())
