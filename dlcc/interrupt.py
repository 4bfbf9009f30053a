"""Stopping a solve: the first SIGINT or SIGTERM asks the iteration to stop, the second interrupts.

While :func:`stop_on_signal` is active, the first signal only sets a flag; :meth:`Method.run
<dlcc.optimize.method.Method.run>` reads it (:func:`requested`) once per iteration and returns its best
feasible iterate, which the solve reports with status ``interrupted``. A second signal raises
KeyboardInterrupt at once, except inside :func:`held`, which postpones it to the end of the block
(a result's files are renamed into place there). Signal handlers live in the main thread only:
elsewhere both context managers do nothing.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM)

_state = {"requested": False, "holding": False, "pending": False}


def requested() -> bool:
    """Whether a stop was requested (a first SIGINT or SIGTERM under :func:`stop_on_signal`)."""
    return _state["requested"]


def _handler(signum, frame):
    if not _state["requested"]:
        _state["requested"] = True
    elif _state["holding"]:
        _state["pending"] = True
    else:
        raise KeyboardInterrupt


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def stop_on_signal():
    """Turn the first SIGINT or SIGTERM into a stop request and a second into KeyboardInterrupt;
    the previous handlers are restored on exit, and the request is cleared."""
    if not _main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    _state.update(requested=False, holding=False, pending=False)
    for s in SIGNALS:
        signal.signal(s, _handler)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, signal.SIG_DFL if h is None else h)
        _state.update(requested=False, holding=False, pending=False)


@contextmanager
def held():
    """Postpone a second signal's KeyboardInterrupt to the end of the block (files being renamed
    into place are all renamed)."""
    if not _main_thread() or _state["holding"]:
        yield
        return
    _state["holding"] = True
    try:
        yield
    finally:
        _state["holding"] = False
    if _state["pending"]:
        _state["pending"] = False
        raise KeyboardInterrupt
