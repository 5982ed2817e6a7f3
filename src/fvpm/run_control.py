"""Stopping a run cleanly on SIGINT (Ctrl-C) or SIGTERM.

Why not Python's default KeyboardInterrupt: the signal lands wherever the interpreter is,
very often inside a numba kernel's return path, where it surfaces as ``SystemError: ...
returned a result with an exception set`` chained over a dozen frames, and the step in flight
is lost. Under :class:`StopRequest` the first SIGINT or SIGTERM only records the request; the
time loop polls :func:`stop_requested` between steps and ends the run there (checkpoint, status
"interrupted"). A second SIGINT raises KeyboardInterrupt at once, for a loop that never polls.
"""

from __future__ import annotations

import logging
import signal
import threading

__all__ = ["StopRequest", "RunInterrupted", "stop_requested", "is_interrupt"]

log = logging.getLogger(__name__)

_active: list["StopRequest"] = []


class RunInterrupted(Exception):
    """A run ended between two steps because SIGINT or SIGTERM was received."""

    def __init__(self, signal_name: str, t: float, step: int):
        super().__init__(f"{signal_name} received: stopped after step {step}, t = {t:.6e} s")
        self.signal_name, self.t, self.step = signal_name, t, step


class StopRequest:
    """Context manager: while active (main thread only; elsewhere it does nothing), SIGINT
    and SIGTERM set :attr:`requested` to the signal's name instead of ending the process."""

    def __init__(self):
        self.requested: str | None = None
        self._previous: dict = {}

    def _handle(self, signum, frame):
        name = signal.Signals(signum).name
        if self.requested is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        if self.requested is None:
            self.requested = name
            log.warning("%s received: stopping after the current step%s", name,
                        " (Ctrl-C again to stop at once)" if signum == signal.SIGINT else "")

    def __enter__(self) -> "StopRequest":
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handle)
        _active.append(self)
        return self

    def __exit__(self, *exc) -> bool:
        _active.remove(self)
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()
        return False


def stop_requested() -> str | None:
    """Name of the signal that asked the innermost active StopRequest to stop, else None."""
    return _active[-1].requested if _active else None


def is_interrupt(exc: BaseException | None) -> bool:
    """Whether ``exc`` is, or was caused by, a Ctrl-C (KeyboardInterrupt) or RunInterrupted:
    numba turns a KeyboardInterrupt raised in a kernel's return path into a SystemError whose
    cause or context is the KeyboardInterrupt."""
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, (KeyboardInterrupt, RunInterrupted)):
            return True
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return False
