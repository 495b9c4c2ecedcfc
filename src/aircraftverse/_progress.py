"""One progress display for every long command: a tqdm bar on a terminal, else a plain line now and then."""

from __future__ import annotations

import sys
import time
from typing import Callable

#: ``line(done, total, elapsed_s) -> text`` of a plain progress line (when stderr is not a terminal)
LineFormat = Callable[[int, int, float], str]


class ProgressBar:
    """Progress of ``total`` steps on stderr.

    On a terminal it is a tqdm bar (``unit``, ``desc``; ``postfix`` text after the counts). Elsewhere (a
    log file, CI) it prints ``line(done, total, elapsed_s)`` whenever ``done`` crosses a multiple of
    ``every`` and at the last step, or nothing when ``line`` is None. ``quiet`` shows nothing at all.
    """

    def __init__(self, total: int, unit: str, *, quiet: bool = False, desc: str | None = None,
                 every: int | None = None, line: LineFormat | None = None, leave: bool = True, min_total: int = 1):
        self.total, self.done, self.quiet, self.line = total, 0, quiet, line
        self.every = every or max(1, total // 20)
        self.t0 = time.perf_counter()
        self.bar = None
        if not quiet and total >= max(1, min_total) and sys.stderr.isatty():
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, unit=unit, desc=desc, dynamic_ncols=True, smoothing=0.1,
                                file=sys.stderr, leave=leave)
            except ImportError:  # pragma: no cover - tqdm is a dependency of every extra that shows progress
                pass

    @property
    def elapsed_s(self) -> float:
        """Seconds since the bar was made."""
        return time.perf_counter() - self.t0

    def update(self, n: int = 1, postfix: str | None = None) -> None:
        """Count ``n`` more steps; ``postfix`` is the bar's trailing text (e.g. the loss)."""
        before, self.done = self.done, self.done + n
        if self.bar is not None:
            self.bar.update(n)
            if postfix is not None:
                self.bar.set_postfix_str(postfix, refresh=False)
        elif not self.quiet and self.line is not None and \
                (self.done // self.every > before // self.every or self.done == self.total):
            print(self.line(self.done, self.total, self.elapsed_s), file=sys.stderr, flush=True)

    def close(self) -> None:
        """Close the bar (if any)."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
