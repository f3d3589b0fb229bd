"""Worker processes exit with their parent.

A ``ProcessPoolExecutor`` worker blocks on its task queue; when the parent is killed (SIGKILL, OOM) the
queue never closes and the worker lives on as an orphan holding a core and memory. Each worker started
by :class:`pawjump.optimize.evaluators.LocalPoolEvaluator` runs :func:`exit_with_parent` as its
initializer: a daemon thread that ends the worker once the parent's pid is gone (checked every
``POLL_S``). Polling the parent pid is portable; Linux's PR_SET_PDEATHSIG would fire on the exit of the
*thread* that forked the worker, which in a pool is not the parent's lifetime.
"""

from __future__ import annotations

import os
import threading

POLL_S = 0.5


def exit_with_parent(parent_pid: int, poll_s: float = POLL_S) -> None:
    """Start the watcher (pool initializer): ``os._exit(1)`` once ``parent_pid`` is no longer our parent."""
    if os.getppid() != parent_pid:   # the parent is already gone
        os._exit(1)

    def watch() -> None:
        while True:
            threading.Event().wait(poll_s)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()
