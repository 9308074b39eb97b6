"""Progress display for long runs: a bar on a terminal, periodic lines otherwise.

Shows simulated time, percentage, steps per second (wall), the last time step, CG
iterations and the estimated time left. ``verbose`` prints one line per step instead.

The first step of a process compiles the Numba kernels unless they are cached (tens of
seconds on a first run), so the rate and the time left are measured from the end of the
first step on: counted from the start, a 0.05 s dam break once showed an ETA of 39
minutes after its first step, and took 51 s.
"""
from __future__ import annotations

import sys
import time


def _clock(seconds: float) -> str:
    if seconds != seconds or seconds == float("inf"):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Progress:
    """Report progress of a run from ``t_start`` to ``t_end`` [s] on ``stream``.

    mode: "bar" (redrawn line, default on a terminal), "lines" (one line every
    ``every`` seconds of wall time, default otherwise), "verbose" (a line per step) or
    "quiet".
    """

    def __init__(self, t_start: float, t_end: float, mode: str | None = None, stream=None,
                 every: float = 5.0, width: int = 24):
        self.stream = stream or sys.stderr
        if mode is None:
            mode = "bar" if getattr(self.stream, "isatty", lambda: False)() else "lines"
        self.mode, self.every, self.width = mode, every, width
        self.t_start, self.t_end = t_start, t_end
        self.wall0 = self.last = time.perf_counter()
        # the first update (after the first step, which may compile) starts the clock of
        # the rate and the time left: (wall, steps, t) then
        self._base = None
        self._drawn = False

    def update(self, t: float, steps: int, dt: float, iterations: int, n: int,
               force: bool = False):
        if self.mode == "quiet":
            return
        now = time.perf_counter()
        first = self._base is None
        if first:
            self._base = (now, steps, t)
        if self.mode == "verbose":
            print(f"step {steps}: t = {t:.6g} s, dt = {dt:.3e} s, CG {iterations} it, "
                  f"{n} particles", file=self.stream, flush=True)
            return
        interval = 0.2 if self.mode == "bar" else self.every
        if not force and now - self.last < interval:
            return
        self.last = now
        elapsed = now - self.wall0
        span = self.t_end - self.t_start
        frac = min(max((t - self.t_start) / span, 0.0), 1.0) if span > 0 else 1.0
        wall1, steps1, t1 = self._base
        since = now - wall1
        if first or since <= 0 or t <= t1:
            # only the first step is done: its time may be mostly compilation
            speed = "first step" if first else "-- steps/s"
            eta = float("nan")
        else:
            speed = f"{(steps - steps1) / since:.1f} steps/s"
            eta = since * max(self.t_end - t, 0.0) / (t - t1)
        text = (f"t = {t:.4f}/{self.t_end:g} s {100 * frac:5.1f}%  step {steps}  "
                f"{speed}  dt {dt:.2e} s  CG {iterations}  "
                f"elapsed {_clock(elapsed)}  ETA {_clock(eta)}")
        if self.mode == "bar":
            k = int(round(frac * self.width))
            print(f"\r[{'#' * k}{'.' * (self.width - k)}] {text}", end="", file=self.stream,
                  flush=True)
            self._drawn = True
        else:
            print(text, file=self.stream, flush=True)

    def note(self, text: str):
        """Print ``text`` on a line of its own (not in quiet mode)."""
        if self.mode == "quiet":
            return
        self.close()
        print(text, file=self.stream, flush=True)

    def close(self):
        if self._drawn:
            print(file=self.stream, flush=True)
            self._drawn = False
