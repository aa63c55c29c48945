"""Ctrl-C (SIGINT) and SIGTERM as a request to stop at the next safe point.

A long render or export must keep what it has done when it is interrupted: an exception
raised at an arbitrary point (inside the GPU bindings, or while the video's container is being
finished) would leave half-built objects and a broken file. Inside :class:`StopRequests` a
signal only sets a flag that the frame loop reads between frames; later signals, while the
output is being finished, are reported and otherwise wait for it.
"""

from __future__ import annotations

import os
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)


def exit_code(signum: int) -> int:
    """The shell's exit status for a process stopped by ``signum`` (130 for Ctrl-C)."""
    return 128 + int(signum)


class StopRequests:
    """Within ``with StopRequests() as stop:``, ``stop.signum`` is the first SIGINT or SIGTERM
    received (None until then). Outside the main thread it installs nothing. After a stop was
    requested, leaving the block ignores these signals for the rest of the process."""

    def __init__(self, first_message: str = "stopping after the frame in progress; "
                 "the frames done are kept", later_message: str = "still finishing the "
                 "output; it will be kept"):
        self.signum: int | None = None
        self.count = 0
        self.first_message = first_message
        self.later_message = later_message
        self._previous: dict[int, object] = {}

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def _handle(self, signum, _frame) -> None:
        self.count += 1
        if self.signum is None:
            self.signum = signum
        message = self.first_message if self.count == 1 else self.later_message
        # os.write: a handler may run while sys.stderr is half-way through a write.
        try:
            os.write(2, f"\npywgsmoke: {signal.Signals(signum).name}: {message}\n".encode())
        except OSError:
            pass

    def __enter__(self) -> StopRequests:
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._previous.items():
            # After a stop the command is ending with that signal's status: a late second
            # Ctrl-C must not turn it into a KeyboardInterrupt traceback on the way out.
            signal.signal(sig, signal.SIG_IGN if self.requested else handler)
        self._previous.clear()
