"""What every subcommand shares: exit codes and argument types."""
from __future__ import annotations

import argparse

EXIT_USAGE = 2      # bad input, refused before any work
EXIT_DIVERGED = 3   # a run blew up
EXIT_INTERRUPTED = 130  # SIGINT / SIGTERM during a study (finished cases are stored)


def floats(text: str) -> list[float]:
    """``1,2.5,3`` -> [1.0, 2.5, 3.0] (an argparse type)."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
