"""Case store: one JSON record (and optional arrays) per case, keyed by a hash of its canonical
parameters and the code version, written atomically the moment the case finishes.

A record is read back only if it parses, is of this code's record format, names its own key and
has every required field; a truncated or corrupt file, or one of another record format, is
reported and treated as missing, so the case is recomputed and never read as data. The JSON file
is the completion marker: arrays (``.npz``) are written first.

Several processes (on one or several hosts) may share a store at once: a case is computed by the
process holding its claim (``<key>.claim``, created atomically with ``O_CREAT | O_EXCL``; see
:class:`Claims`). A full file system stops the study with :class:`StoreFullError`, leaving every
record written before intact and no temporary file behind.
"""
from __future__ import annotations

import errno
import io
import json
import os
import shutil
import socket
import sys
import threading
import time
import uuid
import zipfile
from contextlib import suppress
from pathlib import Path

import numpy as np

from problems.exceptions import UsageError

from ..output.records import atomic_write_bytes, json_bytes, write_all

#: the record format this code writes and reads; a record of another format is never read
FORMAT = 1
REQUIRED = ("format", "key", "spec", "status", "rows", "provenance", "worker")
STATUSES = ("done", "diverged", "failed")
#: a claim on another host is stale when its heartbeat (mtime) is older than this (seconds)
CLAIM_TIMEOUT = float(os.environ.get("HARNESS_CLAIM_TIMEOUT", "600"))
#: a claim file that does not parse (its claimant died between creating and filling it) is
#: stale after this many seconds
CLAIM_GRACE = 10.0
NO_SPACE = (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC))


class StoreFullError(UsageError):
    """The case store's file system is full (or over quota): the study stops, every record
    written before is intact, no temporary file is left; ``--resume`` completes it once space
    is freed. A :class:`UsageError`: the command line prints it and exits with code 2."""

    def __init__(self, root: Path, what: str, needed: int, left: int = 0, per_case: int = 0,
                 label: str = "the case store"):
        self.root, self.what, self.needed, self.left, self.per_case, self.label = \
            Path(root), what, needed, left, per_case, label
        try:
            free = f"{shutil.disk_usage(self.root).free:,} bytes free"
        except OSError:
            free = "free space unknown"
        need = f" needs {needed:,} bytes" if needed else ""
        more = (f"; the {left} case(s) still to run need about {left * per_case:,} bytes more"
                if left and per_case else "")
        super().__init__(
            f"no space left on the file system of {label} {self.root} ({free}): writing "
            f"{what}{need}{more}. Every record written before is intact; free space (or "
            "choose another --store) and complete the study with --resume")

    def with_remaining(self, left: int, per_case: int) -> "StoreFullError":
        return StoreFullError(self.root, self.what, self.needed, left, per_case, self.label)


def _os_write(fd: int, data) -> int:
    """The file-write boundary of the store (tests replace it to fill the disk)."""
    return os.write(fd, data)


def atomic_write(path: Path, data: bytes) -> None:
    """:func:`harness.output.records.atomic_write_bytes` through the store's write boundary."""
    atomic_write_bytes(path, data, writer=_os_write)


def record_bytes(record: dict) -> bytes:
    """A record's file text (what :func:`harness.output.records.write_json` writes)."""
    return json_bytes(record)


class CaseStore:
    """A folder of ``<key>.json`` records (+ ``<key>.npz`` arrays for cases that keep fields)."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def json_path(self, key: str) -> Path:
        return self.root / f"{key}.json"

    def npz_path(self, key: str) -> Path:
        return self.root / f"{key}.npz"

    def claim_path(self, key: str) -> Path:
        return self.root / f"{key}.claim"

    def load(self, key: str, quiet: bool = False) -> dict | None:
        """The finished record of ``key``, or None when absent, truncated, corrupt or of
        another record format (each reported on stderr unless ``quiet``)."""
        path = self.json_path(key)
        if not path.exists():
            return None
        rec, why = self._read(key)
        if why and not quiet:
            print(f"harness: case record {path} {why}; it will be recomputed", file=sys.stderr)
        return rec

    def _read(self, key: str) -> tuple[dict | None, str]:
        path = self.json_path(key)
        try:
            rec = json.loads(path.read_text())
            if isinstance(rec, dict) and rec.get("format") != FORMAT and "format" in rec:
                fmt = rec["format"]
                age = "newer" if isinstance(fmt, int) and fmt > FORMAT else "other"
                return None, (f"is of a {age} record format ({fmt!r}; this code reads format "
                              f"{FORMAT}) and is not read as data")
            ok = (isinstance(rec, dict) and all(k in rec for k in REQUIRED)
                  and rec["key"] == key and rec["status"] in STATUSES
                  and isinstance(rec["rows"], list))
            if ok and rec.get("arrays"):
                with np.load(self.npz_path(key)) as z:
                    z.files  # noqa: B018  (opening validates the zip directory)
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
            return None, f"is unreadable ({exc.__class__.__name__})"
        if not ok:
            return None, "is incomplete or corrupt"
        return rec, ""

    def save(self, record: dict, arrays: dict[str, np.ndarray] | None = None) -> int:
        """Store a finished case (arrays first, then the JSON record that marks it complete);
        returns the bytes written. A full file system raises :class:`StoreFullError` with
        nothing of this case left behind."""
        key = record["key"]
        npz = None
        if arrays:
            buf = io.BytesIO()
            np.savez_compressed(buf, **arrays)
            npz = buf.getvalue()
            record = {**record, "arrays": self.npz_path(key).name}
        data = record_bytes(record)
        npz_new = npz is not None and not self.json_path(key).exists()
        written = 0
        try:
            if npz is not None:
                what = f"the arrays and record of case {key}"
                atomic_write(self.npz_path(key), npz)
                written = len(npz)
            what = f"the record of case {key}"
            atomic_write(self.json_path(key), data)
            return written + len(data)
        except OSError as exc:
            if exc.errno not in NO_SPACE:
                raise
            if npz_new:  # arrays without their record are not a finished case
                with suppress(FileNotFoundError):
                    self.npz_path(key).unlink()
            raise StoreFullError(self.root, what, len(npz or b"") + len(data)) from None

    def arrays(self, key: str) -> dict[str, np.ndarray]:
        with np.load(self.npz_path(key)) as z:
            return {k: z[k] for k in z.files}

    def keys(self) -> list[str]:
        return sorted(p.stem for p in self.root.glob("*.json")) if self.root.exists() else []

    def claims(self, log=None) -> "Claims":
        """This process's claims on cases of the store (``log``: where notes go)."""
        return Claims(self, log)


# ---------------------------------------------------------------------------------- claims

def _proc_stat(pid: int) -> tuple[str, str] | None:
    """(state, start time in clock ticks) of a process from /proc, or None where unavailable."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()
    return fields[0], fields[19]


def _alive(pid: int, proc_start: str | None) -> bool:
    """Whether process ``pid`` of this host is running (not a zombie, not a reused pid)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    stat = _proc_stat(pid)
    if stat is None:
        return True
    state, start = stat
    return state not in ("Z", "X") and (proc_start is None or start == proc_start)


class Claims:
    """The claims one process holds on cases of a store.

    A claim is ``<key>.claim``, created atomically (``O_CREAT | O_EXCL``) and holding the
    claimant's pid, host, start time and a token; it is removed when the case's record is
    stored (or the study stops). A claim is *stale*, and is taken over, when its claimant is
    gone: on the same host, its pid is no longer a running process (a SIGKILL included; a
    zombie or a reused pid counts as gone); on another host, its heartbeat (the file's mtime,
    touched every ``CLAIM_TIMEOUT / 10`` seconds while it is held) is older than
    ``CLAIM_TIMEOUT`` (``HARNESS_CLAIM_TIMEOUT``, default 600 s)."""

    def __init__(self, store: CaseStore, log=None):
        self.store = store
        self.log = log or (lambda msg: print(msg, file=sys.stderr))
        self.host = socket.gethostname()
        self.pid = os.getpid()
        stat = _proc_stat(self.pid)
        self.proc_start = stat[1] if stat else None
        self.held: dict[str, str] = {}  # key -> token
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._beat: threading.Thread | None = None

    # -- taking and releasing
    def acquire(self, key: str) -> bool:
        """Claim ``key``: True if this process now holds it (a stale claim is taken over)."""
        for _ in range(2):
            if self._create(key):
                return True
            if not self._break_if_stale(key):
                return False
        return False

    def _create(self, key: str) -> bool:
        path = self.store.claim_path(key)
        token = uuid.uuid4().hex
        body = json.dumps({"pid": self.pid, "host": self.host, "proc_start": self.proc_start,
                           "started": time.time(), "token": token}).encode()
        try:
            self.store.root.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            return False
        except OSError as exc:
            if exc.errno in NO_SPACE:
                raise StoreFullError(self.store.root, f"the claim of case {key}", len(body)) from None
            raise
        try:
            try:
                write_all(fd, body, _os_write)
            finally:
                os.close(fd)
        except OSError as exc:
            with suppress(FileNotFoundError):
                path.unlink()
            if exc.errno in NO_SPACE:
                raise StoreFullError(self.store.root, f"the claim of case {key}", len(body)) from None
            raise
        with self._lock:
            self.held[key] = token
        self._start_heartbeat()
        return True

    def release(self, key: str) -> None:
        with self._lock:
            token = self.held.pop(key, None)
        if token is None:
            return
        path = self.store.claim_path(key)
        with suppress(FileNotFoundError, ValueError):
            if json.loads(path.read_text()).get("token") == token:
                path.unlink()

    def release_all(self) -> None:
        for key in list(self.held):
            self.release(key)
        self._stop.set()

    def __enter__(self) -> "Claims":
        return self

    def __exit__(self, *exc) -> None:
        self.release_all()

    # -- who holds a claim, and is it stale
    def holder(self, key: str) -> tuple[dict | None, str]:
        """The claim's content (None if it does not parse) and why it is stale ('' if live)."""
        path = self.store.claim_path(key)
        try:
            text = path.read_text()
            mtime = path.stat().st_mtime
        except FileNotFoundError:
            return None, "released"
        return claim_state(text, mtime, self.host)

    def _break_if_stale(self, key: str) -> bool:
        path = self.store.claim_path(key)
        try:
            seen = path.read_text()
            mtime = path.stat().st_mtime
        except FileNotFoundError:
            return True  # released meanwhile: try again
        info, why = claim_state(seen, mtime, self.host)
        if not why:
            return False
        aside = path.with_name(f".{path.name}.stale.{self.pid}.{uuid.uuid4().hex[:8]}")
        try:
            os.rename(path, aside)
        except FileNotFoundError:
            return True  # another process broke it first
        try:
            if aside.read_text() != seen:  # a fresh claim slipped in: put it back
                with suppress(FileExistsError, OSError):
                    os.link(aside, path)
                return False
        finally:
            with suppress(FileNotFoundError):
                aside.unlink()
        who = f"pid {info['pid']} on {info['host']}" if info else "an unknown process"
        self.log(f"harness: the claim on case {key} by {who} is stale ({why}); taking it over")
        return True

    # -- heartbeat, for claims seen from other hosts
    def _start_heartbeat(self) -> None:
        if self._beat is None:
            self._beat = threading.Thread(target=self._heartbeat, daemon=True,
                                          name="claim-heartbeat")
            self._beat.start()

    def _heartbeat(self) -> None:
        while not self._stop.wait(max(0.5, CLAIM_TIMEOUT / 10)):
            with self._lock:
                keys = list(self.held)
            for key in keys:
                with suppress(OSError):
                    os.utime(self.store.claim_path(key))


def claim_state(text: str, mtime: float, host: str | None = None, now: float | None = None
                ) -> tuple[dict | None, str]:
    """(claim content or None, why it is stale or '' while its claimant lives)."""
    host = host or socket.gethostname()
    age = (time.time() if now is None else now) - mtime
    try:
        info = json.loads(text)
        pid = int(info["pid"])
        claim_host = str(info["host"])
    except (ValueError, KeyError, TypeError):
        return None, (f"unreadable claim {age:.0f} s old" if age > CLAIM_GRACE else "")
    if claim_host == host:
        return info, ("" if _alive(pid, info.get("proc_start")) else
                      f"process {pid} is no longer running")
    if age > CLAIM_TIMEOUT:
        return info, f"no heartbeat from host {claim_host} for {age:.0f} s"
    return info, ""


# ------------------------------------------------------------------- inspection (harness store)

def verify_record(store: CaseStore, path: Path) -> tuple[dict | None, list[str]]:
    """A record file and what is wrong with it (empty when it verifies): the JSON parses, is
    of this record format, has every required field, names its own key, the key is the hash of
    its spec and code version, and its arrays (if any) load with every array intact."""
    from .keys import case_key
    key = path.stem
    try:
        rec = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        return None, [f"does not parse ({exc.__class__.__name__}: {exc})"]
    if not isinstance(rec, dict):
        return None, ["is not a JSON object"]
    bad = []
    if rec.get("format") != FORMAT:
        bad.append(f"record format {rec.get('format')!r}, this code reads {FORMAT}")
    missing = [k for k in (*REQUIRED, "code_version") if k not in rec]
    if missing:
        bad.append(f"missing {', '.join(missing)}")
    if rec.get("key") != key:
        bad.append(f"names key {rec.get('key')!r}, not its file name's")
    if rec.get("status") not in STATUSES:
        bad.append(f"status {rec.get('status')!r}")
    if "spec" in rec and "code_version" in rec:
        try:
            expect = case_key(rec["spec"], rec["code_version"])
        except (TypeError, ValueError) as exc:
            expect = f"<{exc}>"
        if expect != key:
            bad.append(f"key does not match its content (spec and code version hash to {expect})")
    if rec.get("arrays"):
        npz = store.root / str(rec["arrays"])
        try:
            with np.load(npz) as z:
                for name in z.files:
                    z[name]  # reading each array checks its CRC
        except Exception as exc:  # OSError, ValueError, EOFError, zipfile.BadZipFile, ...
            bad.append(f"arrays {npz.name} do not load ({exc.__class__.__name__}: {exc})")
    return rec, bad


def store_files(store: CaseStore) -> dict[str, list[Path]]:
    """The store's files by kind: records, arrays, claims, temporary files, others."""
    kinds: dict[str, list[Path]] = {"records": [], "arrays": [], "claims": [], "temporary": [],
                                    "other": []}
    if not store.root.is_dir():
        return kinds
    for p in sorted(store.root.iterdir()):
        if p.name.startswith(".") and (p.name.endswith(".tmp") or ".stale." in p.name):
            kinds["temporary"].append(p)
        elif p.suffix == ".json":
            kinds["records"].append(p)
        elif p.suffix == ".npz":
            kinds["arrays"].append(p)
        elif p.suffix == ".claim":
            kinds["claims"].append(p)
        else:
            kinds["other"].append(p)
    return kinds


def studies_using(store: CaseStore, results: list[Path]) -> list[tuple[Path, dict]]:
    """The studies (``meta.json`` with ``cases`` and ``store``) in ``results`` (each folder
    itself and its subfolders) whose store is this one."""
    root = store.root.resolve()
    found, seen = [], set()
    for folder in results:
        for m in [Path(folder) / "meta.json", *sorted(Path(folder).glob("*/meta.json"))]:
            if m in seen or not m.is_file():
                continue
            seen.add(m)
            try:
                meta = json.loads(m.read_text())
            except (OSError, ValueError):
                continue
            if isinstance(meta, dict) and "cases" in meta and "store" in meta and \
                    (m.parent / meta["store"]).resolve() == root:
                found.append((m, meta))
    return found


def relpath(target: Path, start: Path) -> str:
    return os.path.relpath(Path(target).resolve(), Path(start).resolve())
