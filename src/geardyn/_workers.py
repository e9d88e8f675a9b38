"""Worker processes that end with their parent.

A pool worker (``processes`` sweeps, the paper build) must not outlive the process that
started it: a parent killed with SIGKILL runs no clean-up, and its workers would otherwise
compute on, re-parented to PID 1, for as long as their tasks last. :func:`init_worker` is
the initializer of every such worker:

* on Linux the kernel sends the worker SIGKILL when its parent ends (``prctl`` with
  ``PR_SET_PDEATHSIG``), at once and whatever the worker is doing;
* everywhere a daemon thread compares ``os.getppid()`` with the parent's PID every
  :data:`POLL_SECONDS` and ends the worker (``os._exit``) when it changed;
* Ctrl-C is the parent's to handle: the worker ignores SIGINT (the terminal sends it to the
  whole process group, and a worker interrupted mid-task prints its own traceback and can
  leave the pool's queues locked), and SIGTERM ends it at once (the parent's handler, which
  a forked worker inherits, would raise inside the task instead).
"""

from __future__ import annotations

import os
import signal
import sys
import threading

__all__: list[str] = []

POLL_SECONDS = 0.5  # how often the fallback thread looks at the parent's PID, s
_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def _parent_death_signal() -> bool:
    """Ask the kernel for SIGKILL when the parent ends (Linux); False where unavailable."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):  # pragma: no cover - no libc prctl
        return False


def _watch_parent(parent: int) -> None:
    import time

    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(POLL_SECONDS)


def init_worker(parent: int | None, *initializers) -> None:
    """Initializer of a worker process started by process ``parent``: end with it (see the
    module's docstring), leave SIGINT to it, then run ``initializers`` (callables, no
    arguments). ``parent`` None: the worker's parent now (a forkserver, which itself ends
    when the process that started it does)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    parent = os.getppid() if parent is None else parent
    _parent_death_signal()
    if os.getppid() != parent:  # the parent died before the request above took effect
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="geardyn-parent-watch", daemon=True).start()
    for fn in initializers:
        fn()


def end_pool_workers(pool) -> None:
    """End the worker processes of a :class:`concurrent.futures.ProcessPoolExecutor` at once
    (SIGTERM), for a run that was interrupted or failed: its ``shutdown`` would otherwise wait
    for the tasks in progress. The executor has no public call for this; its processes are
    ours to end, and it then shuts down at once (broken)."""
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        if proc.is_alive():
            proc.terminate()
