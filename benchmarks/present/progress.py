"""A one-line progress bar on stderr for benchmarks that take more than a moment.

    [##########..........]  12/50 runs  world 2/5 crowded  rrtstar  7s, 22s left

It shows runs done out of the total, the world (its number among the
benchmark's worlds) and planner running now (with several jobs, the earliest
of those running), the time so far and an estimate of the time left, appears only once the
benchmark has run for ``DELAY_S`` (a quick run never flickers), redraws in
place and erases itself at the end, so the table printed afterwards is clean.
It stays off with ``--quiet`` and whenever stderr is not a terminal (a log
file or a pipe gets no control characters).
"""

from __future__ import annotations

import shutil
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any, TextIO

DELAY_S = 0.5
BAR_WIDTH = 20


def wanted(stream: TextIO, *, quiet: bool) -> bool:
    """Whether to draw at all: not quiet, and ``stream`` is a terminal."""
    if quiet:
        return False
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def progress_line(
    done: int,
    total: int,
    world: str | None,
    planner: str | None,
    elapsed_s: float,
    width: int = 80,
    *,
    world_number: int | None = None,
    worlds: int | None = None,
) -> str:
    """The bar's text, cut to ``width`` characters.

    ``world_number`` of ``worlds`` says which world the run in progress is on;
    the time left is the time so far per finished run times the runs to go.

    >>> progress_line(5, 20, "crowded", "rrtstar", 3.2, world_number=2, worlds=4)
    '[#####...............]   5/20 runs  world 2/4 crowded  rrtstar  3s, 10s left'
    """
    filled = int(BAR_WIDTH * done / total) if total else BAR_WIDTH
    digits = len(str(total))
    text = f"[{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {done:>{digits + 1}}/{total} runs"
    if world is not None and planner is not None:
        where = f"world {world_number}/{worlds} {world}" if world_number is not None and worlds else world
        text += f"  {where}  {planner}"
    text += f"  {elapsed_s:.0f}s"
    if 0 < done < total:
        text += f", {elapsed_s / done * (total - done):.0f}s left"
    return text[: max(10, width - 1)]


class ProgressBar:
    """Draws the bar; ``update`` is the runner's ``on_record`` callback.

    order : (world, planner) of every run in the order they start, so the
    bar can name the run in progress; use as a context manager so the line
    is erased however the benchmark ends.
    """

    def __init__(
        self,
        order: Sequence[tuple[str, str]],
        *,
        stream: TextIO | None = None,
        enabled: bool = True,
        delay_s: float = DELAY_S,
    ):
        self.order = list(order)
        # each run's world as a number: 1 for the first world in the order, 2 for the next...
        numbers: dict[str, int] = {}
        self._world_numbers = [numbers.setdefault(world, len(numbers) + 1) for world, _ in self.order]
        self._worlds = len(numbers)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and bool(self.order)
        self.delay_s = delay_s
        self.done = 0
        self.shown = False
        self._started = time.monotonic()
        self._lock = threading.Lock()
        self._timer: threading.Timer | None = None

    def __enter__(self) -> ProgressBar:
        self._started = time.monotonic()
        if self.enabled:
            # the first draw comes from a timer, so a long first run is not a blank screen
            self._timer = threading.Timer(self.delay_s, self._draw)
            self._timer.daemon = True
            self._timer.start()
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self.close()

    def update(self, record: dict[str, Any] | None = None, done: int | None = None, total: int | None = None) -> None:
        """One more run finished (``done`` of ``total`` when the runner says so)."""
        with self._lock:
            self.done = done if done is not None else self.done + 1
        if self.enabled and time.monotonic() - self._started >= self.delay_s:
            self._draw()

    def _draw(self) -> None:
        with self._lock:
            if not self.enabled:
                return
            total = len(self.order)
            world, planner = self.order[self.done] if self.done < total else (None, None)
            number = self._world_numbers[self.done] if self.done < total else None
            width = shutil.get_terminal_size((80, 24)).columns
            line = progress_line(
                self.done,
                total,
                world,
                planner,
                time.monotonic() - self._started,
                width,
                world_number=number,
                worlds=self._worlds,
            )
            self.stream.write("\r" + line + "\033[K")
            self.stream.flush()
            self.shown = True

    def close(self) -> None:
        """Stop drawing and erase the line (if one was drawn)."""
        if self._timer is not None:
            self._timer.cancel()
        with self._lock:
            if self.shown:
                self.stream.write("\r\033[K")
                self.stream.flush()
            self.enabled = False
            self.shown = False
