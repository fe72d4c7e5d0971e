"""Versions, git commit and machine, recorded with every result (docs/usage.md)."""
from __future__ import annotations

import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path


def git_commit() -> str:
    """Commit of the source tree (package folder first, then the working directory);
    ``-dirty`` is appended when tracked files other than the outputs under ``results/``
    differ from it (a study rewrites its own tracked meta.json while it runs)."""
    for where in (Path(__file__).resolve().parent, Path.cwd()):
        try:
            sha = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"], capture_output=True,
                                 text=True, timeout=10, check=True).stdout.strip()
            dirty = subprocess.run(["git", "-C", str(where), "status", "--porcelain",
                                    "--untracked-files=no", "--", ":(top)",
                                    ":(top,exclude)results"], capture_output=True, text=True,
                                   timeout=10).stdout.strip()
            return sha + ("-dirty" if dirty else "")
        except (OSError, subprocess.SubprocessError):
            continue
    return "unknown"


def versions() -> dict:
    out = {"python": sys.version.split()[0]}
    for pkg in ("sph-acoustics-bench", "numpy", "numba", "scipy", "pandas", "matplotlib"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def machine() -> dict:
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    return {"platform": platform.platform(), "cpu": cpu, "cores": os.cpu_count(),
            "numba_threads": numba.get_num_threads(), "hostname": platform.node()}


def provenance() -> dict:
    return {"versions": versions(), "git_commit": git_commit(), "machine": machine()}
