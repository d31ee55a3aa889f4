"""Progress of long work (``Study.run``, ``tune``, ``compare`` with ``progress=True``): a tqdm bar
where tqdm is installed, else one plain line on stderr at most every two seconds and one at the
end, in the command line's format (``120/640 runs, 85.2 runs/s, elapsed 1.4 s, ETA 6.1 s``)."""
from __future__ import annotations

import sys
import time
from typing import Any, Optional

#: Seconds between two plain lines.
EVERY = 2.0


def line(done: int, total: int, unit: str, elapsed: float) -> str:
    """The plain line: the Rust command line's own (``fvsc_cli::progress_line``)."""
    from . import _fvsc

    return _fvsc._progress_line(max(int(done), 0), max(int(total), 0), unit, float(elapsed))


class Progress:
    """``total`` items called ``unit``; ``update_to(done)`` as they finish, ``close()`` at the end
    (or use it as a context manager). Does nothing when ``enabled`` is false."""

    def __init__(self, total: int, unit: str, enabled: bool = True, desc: Optional[str] = None) -> None:
        self.total, self.unit, self.enabled, self.desc = int(total), unit, bool(enabled), desc
        self.done = 0
        self.start = self.last = time.monotonic()
        self._bar: Any = None
        if self.enabled:
            try:
                from tqdm.auto import tqdm  # type: ignore[import-untyped]
            except ImportError:
                pass
            else:
                self._bar = tqdm(total=self.total, unit=f" {unit}", desc=desc)

    def update_to(self, done: int) -> None:
        """``done`` items are finished (a count, not an increment)."""
        if not self.enabled:
            return
        done = int(done)
        if self._bar is not None:
            self._bar.update(done - self.done)
        self.done = done
        now = time.monotonic()
        if self._bar is None and now - self.last >= EVERY and done < self.total:
            self.last = now
            self._print(now)

    def _print(self, now: float) -> None:
        head = f"{self.desc}: " if self.desc else ""
        print(head + line(self.done, self.total, self.unit, now - self.start), file=sys.stderr, flush=True)

    def close(self) -> None:
        """Closes the bar, or prints the last line."""
        if not self.enabled:
            return
        self.enabled = False
        if self._bar is not None:
            self._bar.close()
        else:
            self._print(time.monotonic())

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
