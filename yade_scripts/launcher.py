"""Run a YADE script's ``main`` and leave with its status.

YADE's launcher (``yade -x script.py``) swallows exceptions and exits 0; scripts call :func:`run_main` so a
failure prints its traceback and exits 1, and a success exits with ``main``'s own status.
"""
from __future__ import annotations

import os
import sys
import traceback
from typing import Callable


def exit_with(code: int) -> None:
    """Flush and leave with ``code`` at once (no YADE shutdown that could change it)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def run_main(main: Callable[[list[str]], int], argv: list[str]) -> None:
    try:
        status = main(argv)
    except BaseException:  # noqa: BLE001 - report anything, then fail loudly
        traceback.print_exc()
        status = 1
    exit_with(status)
