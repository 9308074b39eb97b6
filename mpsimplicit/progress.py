"""Progress display for long runs: a bar on a terminal, periodic lines otherwise.

Shows simulated time, percentage, steps per second (wall), the last time step, CG
iterations and the estimated time left. ``verbose`` prints one line per step instead.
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
        self.steps0 = None
        self._drawn = False

    def update(self, t: float, steps: int, dt: float, iterations: int, n: int,
               force: bool = False):
        if self.mode == "quiet":
            return
        now = time.perf_counter()
        if self.steps0 is None:
            self.steps0 = steps - 1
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
        rate = (steps - self.steps0) / elapsed if elapsed > 0 else 0.0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        text = (f"t = {t:.4f}/{self.t_end:g} s {100 * frac:5.1f}%  step {steps}  "
                f"{rate:.1f} steps/s  dt {dt:.2e} s  CG {iterations}  "
                f"elapsed {_clock(elapsed)}  ETA {_clock(eta)}")
        if self.mode == "bar":
            k = int(round(frac * self.width))
            print(f"\r[{'#' * k}{'.' * (self.width - k)}] {text}", end="", file=self.stream,
                  flush=True)
            self._drawn = True
        else:
            print(text, file=self.stream, flush=True)

    def close(self):
        if self._drawn:
            print(file=self.stream, flush=True)
            self._drawn = False
