"""Evaluators for the sweep tests (imported by workers as ``sweep_helpers:NAME``)."""

from __future__ import annotations

import os
import time


def logged(params):
    """y = x² + offset, sleeping ``sleep`` s, appending its x to the file ``log`` (one line per call)."""
    time.sleep(float(params.get("sleep", 0.0)))
    if params.get("log"):
        fd = os.open(params["log"], os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{params['x']!r}\n".encode())
        finally:
            os.close(fd)
    x = float(params["x"])
    if x < 0 and params.get("fail_negative"):
        raise ValueError(f"negative x={x}")
    return {"y": x * x + float(params.get("offset", 0.0)), "x_back": x}


def noop(params):
    """A constant, for overhead and memory tests."""
    return {"y": 1.0}
