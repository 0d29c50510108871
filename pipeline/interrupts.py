"""How the command answers an interrupt (SIGINT): at once, or as an exception.

While the command loads its modules, or before a run has finished its first block, an
interrupt ends it at once in one line (status 130): nothing of value has been written yet,
and an interrupt raised inside Python's import machinery or numba's cache loading (on
another thread's behalf) can leave a lock held for good, a hang. From then on it raises
KeyboardInterrupt, which the command handles: cleanup, what was finished kept, one line.
"""

from __future__ import annotations

import os
import signal

_ARMED = {"on": False}


def _handler(signum, frame) -> None:
    if _ARMED["on"]:
        os.write(2, b"binstress: error: interrupted (before any result was written)\n")
        os._exit(130)
    raise KeyboardInterrupt


def arm() -> None:
    """An interrupt from now on ends the process at once (call in the main thread)."""
    _ARMED["on"] = True
    signal.signal(signal.SIGINT, _handler)


def disarm() -> None:
    """An interrupt from now on raises KeyboardInterrupt, as Python's default handler does
    (from any thread: the handler stays, its mode changes)."""
    _ARMED["on"] = False
