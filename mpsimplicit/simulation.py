"""The simulation: runs a model to a stop time, writes output, reports progress.

It never computes physics; the model never writes files.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from .model import BlowUpError, Model


class ConvergenceWarning(UserWarning):
    """The pressure solve did not reach its tolerance in some steps."""


class Simulation:
    """Run ``model`` to ``t_end`` [s], writing a frame every ``output_interval`` [s].

    Parameters
    ----------
    model : Model
    t_end, output_interval : float, s
    path : output HDF5 file, or None for no file
    case : case name stored in the file; config : full configuration stored in the file
    progress : print a progress line about every ``progress_every`` seconds of wall time
    """

    def __init__(self, model: Model, t_end: float, output_interval: float, path=None,
                 case: str = "custom", config: dict | None = None, progress: bool = False,
                 progress_every: float = 5.0):
        self.model = model
        self.t_end = float(t_end)
        self.output_interval = float(output_interval)
        self.path = None if path is None else Path(path)
        self.case = case
        self.config = dict(config or model.config)
        self.progress = progress
        self.progress_every = progress_every
        self.time = 0.0
        self.steps = 0
        self.history = []          # StepInfo of every step
        self.unconverged = 0
        self.wall_time = 0.0

    def run(self):
        """Run to ``t_end``; returns self. A blow-up closes the file (readable) and raises."""
        from . import __version__
        from .io import HDF5Writer

        writer = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            writer = HDF5Writer(self.path, self.config, self.case, self.model.state.dim,
                                __version__)
            writer.frame(self.steps, self.time, self.model.state)
        next_out = self.time + self.output_interval
        t0 = last_report = time.perf_counter()
        status = "finished"
        try:
            while self.time < self.t_end - 1e-12:
                dt = self.model.time_step()
                info = self.model.step(dt)
                self.time += dt
                self.steps += 1
                self.history.append(info)
                if not info.solve.converged:
                    self.unconverged += 1
                self.model.check_health(self.steps, self.time)
                if writer is not None:
                    writer.log(time=self.time, dt=dt, cg_iterations=info.solve.iterations,
                               cg_residual=info.solve.residual,
                               cg_converged=int(info.solve.converged),
                               n_unknowns=info.n_unknowns, n_surface=info.n_surface,
                               n_particles=self.model.state.n, removed=info.n_removed)
                    if self.time >= next_out - 1e-12 or self.time >= self.t_end - 1e-12:
                        writer.frame(self.steps, self.time, self.model.state)
                        next_out += self.output_interval * max(
                            1, int((self.time - next_out) // self.output_interval) + 1)
                now = time.perf_counter()
                if self.progress and now - last_report > self.progress_every:
                    last_report = now
                    self._report(now - t0, info)
        except BlowUpError as err:
            status = f"blow-up: {err}"
            if writer is not None:
                writer.frame(self.steps, self.time, self.model.state)
            raise
        except BaseException as err:
            status = f"interrupted: {type(err).__name__}"
            raise
        finally:
            self.wall_time = time.perf_counter() - t0
            if writer is not None:
                writer.close(status)
        if self.unconverged:
            import warnings
            warnings.warn(f"the pressure solve missed its tolerance in {self.unconverged} of "
                          f"{self.steps} steps (see diagnostics/cg_converged)",
                          ConvergenceWarning, stacklevel=2)
        return self

    def _report(self, elapsed, info):
        frac = self.time / self.t_end
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        print(f"t = {self.time:.4f} / {self.t_end:g} s ({100 * frac:5.1f}%), step "
              f"{self.steps}, dt = {info.dt:.2e} s, CG {info.solve.iterations} it, "
              f"{self.model.state.n} particles, elapsed {elapsed:.0f} s, ETA {eta:.0f} s",
              file=sys.stderr, flush=True)
