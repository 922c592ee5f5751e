"""Progress on the command line: stage lines and a bar for anything longer than about a second.

On a terminal a bar redraws in place (``\\r``); into a pipe or a file only the finished stage
line is printed, so logs stay readable. ``quiet=True`` prints nothing (errors are not
progress and go their own way).
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager
from typing import IO, Iterator, Optional

__all__ = ["Progress"]


class Bar:
    """One bar: ``update(done)`` with 0 <= done <= total; ``close()`` prints the final line."""

    def __init__(self, owner: "Progress", label: str, total: int) -> None:
        self._owner, self.label, self.total = owner, label, max(int(total), 1)
        self.done = 0
        self._t0 = time.perf_counter()
        self._last_draw = 0.0
        self.elapsed_s = 0.0

    def update(self, done: int, total: Optional[int] = None) -> None:
        if total is not None:
            self.total = max(int(total), 1)
        self.done = min(int(done), self.total)
        now = time.perf_counter()
        if self._owner.tty and (now - self._last_draw > 0.1 or self.done == self.total):
            self._last_draw = now
            self._owner._draw(self._line(now, final=False), transient=True)

    def __call__(self, done: int, total: int) -> None:  # usable as a progress callback
        self.update(done, total)

    def _line(self, now: float, *, final: bool) -> str:
        width = 24
        filled = int(round(width * self.done / self.total))
        bar = "#" * filled + "." * (width - filled)
        tail = "done" if final else f"{self.done}/{self.total}"
        return f"{self.label:46.46s} [{bar}] {tail} in {now - self._t0:5.1f} s"

    def close(self) -> float:
        now = time.perf_counter()
        self.elapsed_s = now - self._t0
        self.done = self.total
        self._owner._draw(self._line(now, final=True), transient=False)
        return self.elapsed_s


class Progress:
    """Stage lines and bars on ``stream`` (stderr by default), silent when ``quiet``."""

    def __init__(self, *, quiet: bool = False, stream: Optional[IO[str]] = None,
                 tty: Optional[bool] = None) -> None:
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", lambda: False)
        self.tty = (bool(isatty()) if tty is None else tty) and not quiet
        self._transient = False

    def _draw(self, line: str, *, transient: bool) -> None:
        if self.quiet:
            return
        if self.tty:
            self.stream.write("\r\033[K" + line + ("" if transient else "\n"))
        elif not transient:
            self.stream.write(line + "\n")
        self.stream.flush()
        self._transient = transient

    def note(self, text: str) -> None:
        """A line of information (suppressed by quiet)."""
        if self._transient:
            self.stream.write("\n")
            self._transient = False
        self._draw(text, transient=False)

    @contextmanager
    def bar(self, label: str, total: int) -> Iterator[Bar]:
        """A bar over ``total`` units of work; yields it for ``update`` calls."""
        b = Bar(self, label, total)
        b.update(0)
        yield b
        b.close()

    @contextmanager
    def stage(self, label: str) -> Iterator[Bar]:
        """One indivisible step (a single call into the core or a solver): a one-unit bar whose
        elapsed time keeps ticking on a terminal, closed with its wall time."""
        with self.bar(label, 1) as b:
            stop = threading.Event()
            ticker = None
            if self.tty:
                def tick() -> None:
                    while not stop.wait(0.5):
                        self._draw(b._line(time.perf_counter(), final=False), transient=True)
                ticker = threading.Thread(target=tick, daemon=True)
                ticker.start()
            try:
                yield b
            finally:
                stop.set()
                if ticker is not None:
                    ticker.join()
