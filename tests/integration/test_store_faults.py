"""The case store under concurrency and faults: each fault is provoked for real, and nothing
is lost or corrupted.

- two processes run overlapping studies on one store at once: each case is computed once
  (per-case claims), both studies get identical records for the shared cases;
- a claimant SIGKILLed while it holds a claim: the other process takes the stale claim over;
- a Dask worker SIGKILLed in the middle of a case: the case is rerun on another worker and the
  study equals the local executor's, bitwise;
- a full disk (a test double at the file-write boundary, and a real 200 KiB tmpfs): the study
  stops with exit code 2 naming the store and the space needed, every earlier record intact,
  no temporary file left; ``--resume`` completes it once space is freed;
- records of other code versions and of a newer record format are never read as data,
  reported, and recomputed under ``--resume``;
- ``harness store DIR --check / --gc [--apply]``.
"""
from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pandas as pd
import pytest

import harness.study.runner as runner
import harness.study.store as store_mod
from harness.cli import main
from harness.studies import STUDIES
from harness.study.spec import CaseSpec, Study
from harness.study.store import CaseStore, claim_state, verify_record
from harness.study.threads import numba_threads

from . import held

EPS = ("eps_pre", "eps_vel", "eps_rho", "eps_pre_max", "eps_vel_max", "eps_rho_max")
TIMING = ("wall", "cpu")

# cases as (method, dx, output time, capture) on the Gaussian pulse
# the "slow" cases are held at a barrier (tests.integration.held) for as long as a test needs
SLOW = ("sph", 0.4, 0.03, "")
DASK_SLOW = ("sph", 0.4, 0.025, "")
FAST = [("sph", 0.4, 0.002 * (i + 2), "") for i in range(7)]  # well under a second each
X1, X2, A1, B1 = FAST[0], FAST[1], FAST[2], FAST[3]
STUDY_DEFS = {
    # two studies sharing three cases, listed in different orders
    "toy-a": [SLOW, X1, X2, A1],
    "toy-b": [SLOW, X2, X1, B1],
    "toy-dask": [DASK_SLOW, FAST[4], FAST[5]],
    "toy-disk": FAST[:4],
    "toy-versions": FAST[:2],
    "toy-store": [FAST[0], FAST[1], ("sph", 0.4, 0.004, "snapshot")],
}

def toy(name: str) -> Study:
    return Study(name, "a test study", lambda quick: [
        CaseSpec("gaussian", m, {"dx": dx}, (t,), capture=c) for m, dx, t, c in STUDY_DEFS[name]],
        lambda data: [])


@pytest.fixture
def driver(tmp_path):
    """``harness ARGS`` in another process on one numba thread, with the toy studies
    registered (tests.integration.held)."""
    def start(args: list[str], log: Path, **env: str) -> subprocess.Popen:
        return held.spawn(args, log, TOY_STUDIES=json.dumps(STUDY_DEFS), NUMBA_NUM_THREADS="1",
                          **env)
    return start


@pytest.fixture
def studies(monkeypatch):
    for name in STUDY_DEFS:
        monkeypatch.setitem(STUDIES, name, toy(name))


@pytest.fixture(autouse=True)
def one_numba_thread():
    """Cases run in this process on one numba thread, as the drivers' do (NUMBA_NUM_THREADS=1):
    tiny cases, and no thrashing when the machine is busy."""
    with numba_threads(1):
        yield


def trace_lines(path: Path) -> list[tuple[int, str]]:
    if not path.exists():
        return []
    return [(int(p), k) for p, k in (line.split() for line in path.read_text().splitlines())]


def key_of(study: str, case: tuple) -> str:
    spec = toy(study).cases(False)[STUDY_DEFS[study].index(case)]
    canon = spec.canonical()
    return runner.case_key(canon, runner.spec_code_version(canon))


def records(store: Path) -> dict[str, dict]:
    return {p.stem: json.loads(p.read_text()) for p in store.glob("*.json")}


def leftovers(store: Path) -> list[str]:
    """Temporary files, claims and arrays without a record: never left behind."""
    return sorted(p.name for p in store.iterdir()
                  if p.name.endswith((".tmp", ".claim")) or ".stale." in p.name
                  or (p.suffix == ".npz" and not p.with_suffix(".json").exists()))


def numbers(csv: Path) -> pd.DataFrame:
    df = pd.read_csv(csv)
    return df[[c for c in df.columns if not c.startswith(TIMING)]]


# ------------------------------------------------------------------------------ concurrency

def test_two_processes_compute_each_shared_case_once(driver, tmp_path):
    """``harness study toy-a`` and ``harness study toy-b`` on one store, started together:
    the slow shared case is claimed by one, the other runs its other cases and waits for that
    record; every case is computed exactly once and both studies read identical records.
    The slow case is held (a barrier) until the other process has logged that it waits, so
    the interleaving is the one asserted however the processes are scheduled."""
    store, trace, go, hold = (tmp_path / n for n in ("store", "trace", "go", "hold"))
    slow = key_of("toy-a", SLOW)
    procs = {name: driver(["study", name, "--out", str(tmp_path / name), "--store",
                           str(store)], tmp_path / f"{name}.log", TRACE=str(trace),
                          GO=str(go), HOLD=str(hold), HOLD_KEY=slow) for name in ("toy-a", "toy-b")}
    held.release_together(go, list(procs.values()))
    held.wait_for(lambda: len(held.reached(hold)) == 1, "the slow case held", procs.values())
    logs = [tmp_path / f"{n}.log" for n in procs]
    held.wait_for(lambda: any("waiting for their records" in f.read_text() for f in logs),
                  "a process waiting for the held case", procs.values())
    hold.touch()
    for name, p in procs.items():
        assert p.wait(timeout=held.HANG) == 0, (tmp_path / f"{name}.log").read_text()
    logs = {n: (tmp_path / f"{n}.log").read_text() for n in procs}
    computed = Counter(k for _, k in trace_lines(trace))
    shared = {key_of("toy-a", c) for c in (SLOW, X1, X2)}
    every = shared | {key_of("toy-a", A1), key_of("toy-b", B1)}
    assert set(computed) == every and set(computed.values()) == {1}, computed
    # the three shared cases each reached the study that did not compute them via the store
    reused = sum(int(line.split(": ")[1].split()[0]) for text in logs.values()
                 for line in text.splitlines() if "computed meanwhile by another process" in line)
    assert reused == len(shared), logs
    holder = held.reached(hold)[0]
    waiter = next(n for n, p in procs.items() if p.pid != holder)
    assert "waiting for their records" in logs[waiter] and f"pid {holder}" in logs[waiter]
    a, b = (pd.read_csv(tmp_path / n / "runs.csv") for n in procs)
    assert (a.status == "done").all() and (b.status == "done").all()
    sa = a[a.case.isin(shared)].sort_values("case").reset_index(drop=True)
    sb = b[b.case.isin(shared)].sort_values("case").reset_index(drop=True)
    pd.testing.assert_frame_equal(sa, sb)  # the same records, timings included
    assert leftovers(store) == []
    assert all(not verify_record(CaseStore(store), p)[1] for p in store.glob("*.json"))


def test_a_sigkilled_claimant_is_taken_over(driver, tmp_path):
    """SIGKILL the process that holds the claim of the slow shared case while it computes it
    (held at a barrier inside the case): the other process finds the claimant's pid gone,
    takes the stale claim over, computes the case and finishes; the killed study completes
    with --resume."""
    store, trace, go, hold = (tmp_path / n for n in ("store", "trace", "go", "hold"))
    names = ("toy-a", "toy-b")
    slow = key_of("toy-a", SLOW)
    procs = {n: driver(["study", n, "--out", str(tmp_path / n), "--store", str(store)],
                       tmp_path / f"{n}.log", TRACE=str(trace), GO=str(go), HOLD=str(hold),
                       HOLD_KEY=slow) for n in names}
    held.release_together(go, list(procs.values()))
    held.wait_for(lambda: held.reached(hold), "the slow case held", procs.values())
    holder_pid = held.reached(hold)[0]
    assert [p for p, k in trace_lines(trace) if k == slow] == [holder_pid]
    victim = next(n for n, p in procs.items() if p.pid == holder_pid)
    survivor = next(n for n in names if n != victim)
    assert store.joinpath(f"{slow}.claim").exists()
    os.killpg(holder_pid, signal.SIGKILL)
    procs[victim].wait()
    hold.touch()  # the survivor's own run of the case goes through
    assert procs[survivor].wait(timeout=held.HANG) == 0, \
        (tmp_path / f"{survivor}.log").read_text()
    log = (tmp_path / f"{survivor}.log").read_text()
    assert f"the claim on case {slow} by pid {holder_pid}" in log
    assert "is no longer running" in log and "taking it over" in log
    runs = [p for p, k in trace_lines(trace) if k == slow]
    assert runs == [holder_pid, procs[survivor].pid]  # killed mid-case, then computed once more
    rec = CaseStore(store).load(slow)
    assert rec["status"] == "done" and rec["worker"]["pid"] == procs[survivor].pid
    assert (pd.read_csv(tmp_path / survivor / "runs.csv").status == "done").all()
    assert not list(store.glob("*.claim"))
    resumed = driver(["study", victim, "--out", str(tmp_path / victim), "--store", str(store),
                      "--resume"], tmp_path / "resume.log")
    assert resumed.wait(timeout=held.HANG) == 0, (tmp_path / "resume.log").read_text()
    text = (tmp_path / "resume.log").read_text()
    # the killed study's first case was the held one: its three shared cases are stored now
    assert "3 already stored" in text, text
    assert (pd.read_csv(tmp_path / victim / "runs.csv").status == "done").all()
    assert leftovers(store) == []


def test_stale_claim_rules(tmp_path):
    """Same host: stale once the pid is gone (a zombie counts as gone); another host: stale
    once its heartbeat (mtime) is older than the timeout; a claim that does not parse: stale
    after a grace period. A live claim is never taken over; claims are exclusive."""
    host = "this-host"
    me = json.dumps({"pid": os.getpid(), "host": host, "proc_start": None})
    assert claim_state(me, time.time() - 1e6, host)[1] == ""   # alive: age does not matter
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    gone = json.dumps({"pid": child.pid, "host": host, "proc_start": None})
    assert claim_state(gone, time.time(), host)[1] == ""
    child.kill()
    os.waitid(os.P_PID, child.pid, os.WEXITED | os.WNOWAIT)  # exited, not reaped: a zombie
    assert "no longer running" in claim_state(gone, time.time(), host)[1]
    child.wait()
    assert "no longer running" in claim_state(gone, time.time(), host)[1]
    other = json.dumps({"pid": 1, "host": "elsewhere", "proc_start": None})
    now = time.time()
    assert claim_state(other, now - store_mod.CLAIM_TIMEOUT + 5, host, now)[1] == ""
    assert "no heartbeat" in claim_state(other, now - store_mod.CLAIM_TIMEOUT - 5, host, now)[1]
    assert claim_state("", now - 1, host, now)[1] == ""
    assert "unreadable" in claim_state("{", now - store_mod.CLAIM_GRACE - 1, host, now)[1]
    # exclusive: a second claimant (another Claims, as another process would be) is refused
    cs = CaseStore(tmp_path)
    first, second = cs.claims(), cs.claims()
    assert first.acquire("k") and not second.acquire("k")
    first.release("k")
    assert not (tmp_path / "k.claim").exists() and second.acquire("k")
    second.release_all()
    # a claim of a dead pid on this host is taken over
    (tmp_path / "d.claim").write_text(json.dumps({"pid": child.pid, "host": first.host,
                                                  "proc_start": None}))
    assert first.acquire("d") and first.held.get("d")
    first.release_all()
    assert not list(tmp_path.glob("*.claim")) and not list(tmp_path.glob(".*"))


# ------------------------------------------------------------------------------------- Dask

def test_dask_worker_killed_mid_case_is_rerun_elsewhere(driver, tmp_path):
    """SIGKILL the Dask worker process running the slow case (held at a barrier inside it):
    the scheduler reruns the case on another worker, the study completes, and every eps
    value equals the local executor's bitwise."""
    trace, hold = tmp_path / "trace", tmp_path / "hold"
    out, store = tmp_path / "dask", tmp_path / "dstore"
    slow = key_of("toy-dask", DASK_SLOW)
    proc = driver(["study", "toy-dask", "--executor", "dask", "--jobs", "2", "--out",
                   str(out), "--store", str(store)], tmp_path / "dask.log",
                  TRACE=str(trace), HOLD=str(hold), HOLD_KEY=slow)
    held.wait_for(lambda: held.reached(hold), "the slow case held in a worker", [proc])
    worker = held.reached(hold)[0]
    assert worker != proc.pid  # the case runs in a worker process, not in the client
    assert [p for p, k in trace_lines(trace) if k == slow] == [worker]
    os.kill(worker, signal.SIGKILL)
    hold.touch()  # the rerun on another worker goes through
    assert proc.wait(timeout=held.HANG) == 0, (tmp_path / "dask.log").read_text()
    runs = [p for p, k in trace_lines(trace) if k == slow]
    assert len(runs) == 2 and runs[0] == worker and runs[1] != worker
    rec = CaseStore(store).load(slow)
    assert rec["status"] == "done" and rec["worker"]["pid"] == runs[1]
    assert rec["worker"]["executor"] == "dask"
    # the same study on the local executor, in another store
    ref, ref_store = tmp_path / "local", tmp_path / "lstore"
    local = driver(["study", "toy-dask", "--out", str(ref), "--store", str(ref_store)],
                   tmp_path / "local.log")
    assert local.wait(timeout=held.HANG) == 0, (tmp_path / "local.log").read_text()
    d, loc = records(store), records(ref_store)
    assert set(d) == set(loc)
    for k in d:
        assert [[r[e] for e in EPS] for r in d[k]["rows"]] == \
            [[r[e] for e in EPS] for r in loc[k]["rows"]], k
    how = ["numba_threads", "concurrency"]  # how the cases ran, which differs by design
    pd.testing.assert_frame_equal(numbers(out / "runs.csv").drop(columns=how),
                                  numbers(ref / "runs.csv").drop(columns=how))
    assert leftovers(store) == []


# ---------------------------------------------------------------------------------- full disk

def _fill_after(monkeypatch, budget: int) -> None:
    """The store's file-write boundary writes ``budget`` bytes in all, then ENOSPC."""
    left = [budget]
    real = os.write

    def write(fd, data):
        if left[0] <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = real(fd, bytes(data[:left[0]]))
        left[0] -= n
        return n

    monkeypatch.setattr(store_mod, "_os_write", write)


def _check_stopped(code: int, err: str, store: Path, n_kept: int) -> dict[str, tuple]:
    assert code == 2, err
    assert "Traceback" not in err
    assert f"no space left on the file system of the case store {store}" in err
    assert "needs" in err and "bytes" in err and "--resume" in err
    cs = CaseStore(store)
    kept = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in store.glob("*.json")}
    assert len(kept) == n_kept
    assert all(cs.load(Path(n).stem) is not None and not verify_record(cs, store / n)[1]
               for n in kept)
    assert leftovers(store) == []
    return kept


def _check_resumed(out: Path, store: Path, kept: dict, ref: Path, capsys) -> None:
    assert main(["study", "toy-disk", "--out", str(out), "--store", str(store),
                 "--resume"]) == 0
    assert f"{len(kept)} already stored" in capsys.readouterr().err
    for name, (data, mtime) in kept.items():
        assert (store / name).read_bytes() == data and (store / name).stat().st_mtime_ns == mtime
    pd.testing.assert_frame_equal(numbers(out / "runs.csv"), numbers(ref / "runs.csv"))
    assert leftovers(store) == []


@pytest.fixture(scope="module")
def disk_ref(tmp_path_factory) -> tuple[Path, list[int]]:
    """toy-disk on a roomy disk: the reference result and its record sizes, in case order."""
    ref = tmp_path_factory.mktemp("disk") / "ref"
    with pytest.MonkeyPatch.context() as mp, numba_threads(1):
        mp.setitem(STUDIES, "toy-disk", toy("toy-disk"))
        assert main(["study", "toy-disk", "--out", str(ref)]) == 0
    meta = json.loads((ref / "meta.json").read_text())
    return ref, [(ref / "cases" / f"{c['key']}.json").stat().st_size for c in meta["cases"]]


def test_full_disk_test_double(disk_ref, studies, tmp_path, monkeypatch, capsys):
    """ENOSPC from the file-write boundary half-way through the third record."""
    ref, sizes = disk_ref
    capsys.readouterr()
    claim = 200  # a claim file's bytes, written before each case
    _fill_after(monkeypatch, sizes[0] + sizes[1] + 3 * claim + sizes[2] // 2)
    out, store = tmp_path / "out", tmp_path / "store"
    code = main(["study", "toy-disk", "--out", str(out), "--store", str(store)])
    kept = _check_stopped(code, capsys.readouterr().err, store, 2)
    assert json.loads((out / "meta.json").read_text())["status"] == "running"
    monkeypatch.setattr(store_mod, "_os_write", os.write)  # space freed
    _check_resumed(out, store, kept, ref, capsys)


@pytest.fixture
def small_fs(tmp_path):
    mnt = tmp_path / "small"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", str(mnt)],
                         capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs (needs root / CAP_SYS_ADMIN): "
                    f"{res.stderr.strip()}")
    yield mnt
    subprocess.run(["umount", str(mnt)], check=False)


def test_full_disk_for_real(disk_ref, studies, small_fs, tmp_path, capsys):
    """The store on a 200 KiB tmpfs filled but for room for two records."""
    ref, sizes = disk_ref
    capsys.readouterr()
    page = os.statvfs(small_fs).f_frsize
    pages = lambda n: -(-n // page)  # noqa: E731
    store = small_fs / "cases"
    store.mkdir()
    # two records and a claim fit; the third record does not (its temporary file fails)
    room = (pages(sizes[0]) + pages(sizes[1]) + 1) * page + page // 2
    filler = small_fs / "filler"
    filler.write_bytes(b"\1" * (shutil.disk_usage(small_fs).free - room))
    out = tmp_path / "out"
    code = main(["study", "toy-disk", "--out", str(out), "--store", str(store)])
    kept = _check_stopped(code, capsys.readouterr().err, store, 2)
    filler.unlink()  # space freed
    _check_resumed(out, store, kept, ref, capsys)


# ---------------------------------------------------------------------------- code versions

def test_records_of_other_code_versions_and_formats(studies, tmp_path, monkeypatch, capsys):
    """Records written by older and newer code (other code versions: other keys) are reported
    in the one-line summary and never read; the cases are recomputed. A record of a newer
    record format at the study's own key is refused as data and recomputed."""
    real = runner.spec_code_version
    out, store = tmp_path / "out", tmp_path / "store"
    n = len(STUDY_DEFS["toy-versions"])
    for fake in ("0.0.1", "99.0.0"):  # the package version leads the code version
        monkeypatch.setattr(runner, "spec_code_version",
                            lambda c, fake=fake: fake + "+" + real(c).split("+", 1)[1])
        assert main(["study", "toy-versions", "--out", str(tmp_path / fake), "--store",
                     str(store)]) == 0
    monkeypatch.setattr(runner, "spec_code_version", real)
    for rec in records(store).values():  # poison them: never to be read as data
        rec["rows"][0]["eps_pre"] = -1.0
        store_mod.atomic_write(store / f"{rec['key']}.json", store_mod.record_bytes(rec))
    capsys.readouterr()
    assert main(["study", "toy-versions", "--out", str(out), "--store", str(store),
                 "--resume"]) == 0
    err = capsys.readouterr().err
    assert f"{n} cases, 0 already stored, {n} to run" in err
    assert f"{2 * n} stored records of other code versions ignored" in err
    rows = pd.read_csv(out / "runs.csv")
    assert (rows.eps_pre > 0).all()
    current = {real(c.canonical()) for c in toy("toy-versions").cases(False)}
    assert set(rows.code_version) == current
    # a record of a newer record format, at the study's own key
    key = json.loads((out / "meta.json").read_text())["cases"][0]["key"]
    rec = json.loads(store.joinpath(f"{key}.json").read_text())
    newer = {**rec, "format": store_mod.FORMAT + 1, "rows": [{**rec["rows"][0], "eps_pre": -1.0}]}
    store_mod.atomic_write(store / f"{key}.json", store_mod.record_bytes(newer))
    assert CaseStore(store).load(key) is None
    assert main(["study", "toy-versions", "--out", str(out), "--store", str(store),
                 "--resume"]) == 0
    err = capsys.readouterr().err
    assert f"{key}.json is of a newer record format ({store_mod.FORMAT + 1}" in err
    assert "not read as data" in err and f"{n - 1} already stored, 1 to run" in err
    again = json.loads(store.joinpath(f"{key}.json").read_text())
    assert again["format"] == store_mod.FORMAT and again["rows"][0]["eps_pre"] > 0


# ------------------------------------------------------------------------------ harness store

def test_store_command_lists_checks_and_collects(studies, tmp_path, capsys):
    results = tmp_path / "results"
    store = results / "cases"
    assert main(["study", "toy-store", "--out", str(results / "toy-store"), "--store",
                 str(store)]) == 0
    # records no study in results/ refers to: a study run elsewhere on the same store
    assert main(["study", "toy-disk", "--out", str(tmp_path / "elsewhere"), "--store",
                 str(store)]) == 0
    used = {c["key"] for c in json.loads((results / "toy-store" / "meta.json").read_text())["cases"]}
    unused = set(CaseStore(store).keys()) - used
    assert len(unused) == len(set(map(tuple, STUDY_DEFS["toy-disk"])) - set(STUDY_DEFS["toy-store"]))
    (store / ".x.json.abc.tmp").write_bytes(b"half")  # a killed writer's left-over
    os.utime(store / ".x.json.abc.tmp", (time.time() - 7200,) * 2)
    capsys.readouterr()

    n = len(used | unused)
    assert main(["store", str(store), "--check"]) == 0
    text = capsys.readouterr().out
    codes = {r["code_version"] for r in records(store).values()}  # fdtd's and sph's
    assert f"{store}: {n} records" in text and f"{n} done" in text
    assert f"{len(codes)} code version{'s' if len(codes) > 1 else ''}:" in text
    assert all(c in text for c in codes)
    assert f"check: {n} of {n} records verified, 0 failed" in text
    assert "1 temporary file(s) (1 older than 1 h)" in text

    before = sorted(p.name for p in store.iterdir())
    assert main(["store", str(store), "--gc"]) == 0
    text = capsys.readouterr().out
    assert f"gc: {len(unused)} record(s) no study refers to" in text
    assert all(k in text for k in unused) and not any(k in text for k in used)
    assert "dry run, nothing removed" in text
    assert sorted(p.name for p in store.iterdir()) == before
    assert main(["store", str(store), "--apply"]) == 2
    assert main(["store", str(store), "--gc", "--apply"]) == 0
    assert set(CaseStore(store).keys()) == used and leftovers(store) == []
    assert not list(store.glob(".*"))
    assert main(["store", str(store), "--gc", "--results", str(tmp_path / "nowhere")]) == 2
    capsys.readouterr()

    # faults: a truncated record, a record whose key does not match its content, a newer
    # record format, truncated arrays
    keys = sorted(used)
    meta = json.loads((results / "toy-store" / "meta.json").read_text())
    with_arrays = next(c["key"] for c in meta["cases"]
                       if json.loads((store / f"{c['key']}.json").read_text()).get("arrays"))
    plain = [k for k in keys if k != with_arrays]
    p = store / f"{plain[0]}.json"
    p.write_bytes(p.read_bytes()[:60])
    rec = json.loads((store / f"{plain[1]}.json").read_text())
    rec["spec"]["disc"]["dx"] = 0.5
    store_mod.atomic_write(store / f"{plain[1]}.json", store_mod.record_bytes(rec))
    npz = store / f"{with_arrays}.npz"
    npz.write_bytes(npz.read_bytes()[: npz.stat().st_size // 2])
    assert main(["store", str(store), "--check"]) == 1
    text = capsys.readouterr().out
    assert f"FAILED {plain[0]}.json: does not parse" in text
    assert f"FAILED {plain[1]}.json: key does not match its content" in text
    assert f"FAILED {with_arrays}.json: arrays {with_arrays}.npz do not load" in text
    assert f"check: 0 of {len(keys)} records verified, {len(keys)} failed" in text
    rec = json.loads((store / f"{with_arrays}.json").read_text())
    store_mod.atomic_write(store / f"{with_arrays}.json",
                           store_mod.record_bytes({**rec, "format": store_mod.FORMAT + 1}))
    assert main(["store", str(store), "--check"]) == 1
    assert f"record format {store_mod.FORMAT + 1}, this code reads {store_mod.FORMAT}" in \
        capsys.readouterr().out
