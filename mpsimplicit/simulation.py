"""The simulation: runs a model to a stop time, writes output, probes and checkpoints,
reports progress, and survives interruption.

It never computes physics; the model never writes files.

Files of a run with output path ``DIR/NAME.h5``: ``NAME.h5`` (frames, diagnostics, probes),
``NAME.xdmf`` (opens in ParaView), ``NAME.checkpoint.h5`` (restart state, written every
``checkpoint_interval``, at the end and on Ctrl-C/SIGTERM) and ``NAME.log`` (run log).
"""
from __future__ import annotations

import logging
import signal
import threading
import time
import warnings
from pathlib import Path

from . import cases
from ._version import __version__
from .errors import BlowUpError
from .io import HDF5Writer
from .io.checkpoint import read_checkpoint, write_checkpoint
from .jit_cache import kernels_cached
from .model import Model
from .options import RunOptions
from .parameters import ConfigError
from .particles import ParticleState
from .probes import Probes
from .progress import Progress


class ConvergenceWarning(UserWarning):
    """The pressure solve did not reach its tolerance in some steps."""


class RunInterrupted(KeyboardInterrupt):
    """The run was stopped by Ctrl-C or SIGTERM after a complete step; the output file is
    closed and a checkpoint written (``checkpoint``: its path, or None without output)."""

    def __init__(self, signame: str, t: float, steps: int, checkpoint):
        self.signame, self.time, self.steps, self.checkpoint = signame, t, steps, checkpoint
        where = f"; continue with `mpsimplicit run --restart {checkpoint}`" if checkpoint else ""
        super().__init__(f"{signame} at step {steps}, t = {t:.6g} s{where}")


#: Parameters a restart may change: they set how far and how often, not the physics.
RESTART_CHANGEABLE = ("t_end", "output_interval", "checkpoint_interval", "probe_interval")


_RUN_NAMES = frozenset(p.name for p in RunOptions.PARAMETERS)


def _run_config(config: dict, solver: dict) -> dict:
    """The configuration a run records: the physics as the model runs it (its options
    over the case's dict), and how far and how often as ``config`` says (a restart's
    changed ``t_end`` or intervals are not in the rebuilt model's options)."""
    return {**config, **{k: v for k, v in solver.items()
                         if k not in _RUN_NAMES or k not in config}}


class Simulation:
    """Run ``model`` to ``t_end`` [s], writing a frame every ``output_interval`` [s].

    Parameters
    ----------
    model : Model
    t_end, output_interval : float, s
    path : output HDF5 file, or None for no files
    case : case name stored in the file; config : full configuration stored in the file
        (it also gives ``checkpoint_interval``, the probes and ``probe_interval``)
    progress : True/False, or a mode of :class:`~mpsimplicit.progress.Progress`
        ("bar", "lines", "verbose", "quiet")
    """

    def __init__(self, model: Model, t_end: float, output_interval: float, path=None,
                 case: str = "model", config: dict | None = None, progress=False,
                 progress_every: float = 5.0):
        self.model = model
        self.t_end = float(t_end)
        self.output_interval = float(output_interval)
        self.path = None if path is None else Path(path)
        self.case = case
        self.config = _run_config(config or {}, model.options.to_config())
        self.progress = progress
        self.progress_every = progress_every
        self.checkpoint_interval = float(self.config.get("checkpoint_interval", 0.0))
        self.probes = Probes.from_config(self.config, model.state.dim, model.state)
        self.time = 0.0
        self.steps = 0
        self.steps_run = 0         # steps taken by this process (a restart counts anew)
        self.cg_iterations = 0     # their CG iterations, summed
        self.unconverged = 0
        self._leaked_logged = 0
        self.wall_time = 0.0
        self.next_output = self.output_interval
        self.next_probe = 0.0
        self.next_checkpoint = self.checkpoint_interval or float("inf")
        self.checkpoints_written = 0
        self._resume = None
        self._stop = None
        self.writer = None

    # -- files -----------------------------------------------------------------------------
    @property
    def checkpoint_path(self):
        return None if self.path is None else self.path.with_suffix(".checkpoint.h5")

    @property
    def log_path(self):
        return None if self.path is None else self.path.with_suffix(".log")

    @classmethod
    def restart(cls, checkpoint, model: Model | None = None, progress=False,
                **changes) -> Simulation:
        """A simulation continuing from ``checkpoint`` (a path). The model is rebuilt from
        the checkpoint's case and configuration unless given (a custom model must be built
        the same way as the original). ``changes`` may set :data:`RESTART_CHANGEABLE`."""
        ck = read_checkpoint(checkpoint)
        config = dict(ck.config)
        for k, v in changes.items():
            if k not in RESTART_CHANGEABLE:
                raise ConfigError(f"{k} cannot change on restart (it changes the physics of "
                                  f"the run); changeable: {', '.join(RESTART_CHANGEABLE)}")
            config[k] = v
        # "custom" without walls: a model built in Python by an earlier version
        known = ck.case in cases.CASES and not (ck.case == "custom"
                                                and "walls" not in ck.config)
        if changes:
            config = cases.configure(ck.case, config) if known else config
        if model is None:
            if not known:
                raise ConfigError(f"checkpoint of a custom model ({ck.case!r}): pass the "
                                  f"model to Simulation.restart")
            # built as the run was, with its own t_end: the custom case's moving walls
            # size the domain and the velocity scale from their travel over the run (a
            # run continued past it stops with a blow-up if a wall leaves the domain)
            build = {k: v for k, v in config.items() if k not in RESTART_CHANGEABLE}
            model, _ = cases.build(ck.case, **build, t_end=ck.config["t_end"])
        model.restore(ParticleState(**ck.state), ck.model)
        out = ck.path.parent / ck.output["file"] if ck.output.get("file") else None
        sim = cls(model, config["t_end"], config["output_interval"], path=out, case=ck.case,
                  config=config, progress=progress)
        sim.time, sim.steps = ck.time, ck.steps
        sim.next_output = ck.schedule["next_output"]
        sim.next_probe = ck.schedule["next_probe"]
        sim.next_checkpoint = ck.schedule["next_checkpoint"]
        if "checkpoint_interval" in changes:
            sim.next_checkpoint = (ck.time + sim.checkpoint_interval
                                   if sim.checkpoint_interval > 0 else float("inf"))
        if "output_interval" in changes:
            sim.next_output = ck.time + sim.output_interval
        sim.unconverged = int(ck.counters.get("unconverged", 0))
        sim._leaked_logged = model.boundaries.counters().get("particles_leaked", 0)
        sim._resume = ck
        return sim

    def write_checkpoint(self):
        """Write the restart checkpoint now (between steps)."""
        if self.path is None:
            return None
        if self.writer is not None:
            self.writer.flush()
        output = {"file": self.path.name,
                  "frames": self.writer.frames if self.writer else 0,
                  "diagnostics": self.writer.diagnostic_rows if self.writer else 0,
                  "probes": self.writer.probe_samples if self.writer else 0}
        path = write_checkpoint(
            self.checkpoint_path, case=self.case, config=self.config, time=self.time,
            steps=self.steps, output=output, counters={"unconverged": self.unconverged},
            schedule={"next_output": self.next_output, "next_probe": self.next_probe,
                      "next_checkpoint": self.next_checkpoint},
            state=self.model.state, model_state=self.model.checkpoint_state(),
            package_version=__version__)
        self.checkpoints_written += 1
        return path

    # -- the loop --------------------------------------------------------------------------
    def run(self):
        """Run to ``t_end``; returns self.

        A blow-up writes the bad state as a last frame, closes the file (readable) and raises
        :class:`BlowUpError`. Ctrl-C or SIGTERM stops after the current step, writes a
        checkpoint, closes the file and raises :class:`RunInterrupted`.
        """
        log = self._open_log()
        self.writer = self._open_writer(log)
        if self._resume is None and not self.probes.empty:
            self._sample_probes()
        mode = self.progress if isinstance(self.progress, str) else (
            None if self.progress else "quiet")
        bar = Progress(self.time, self.t_end, mode, every=self.progress_every)
        if kernels_cached() is False:
            bar.note("compiling the numerical kernels: a first run takes 30-60 s longer "
                     "(two cores); later runs load them from Numba's cache")
        status = "finished"
        t0 = time.perf_counter()
        handlers = self._catch_signals()
        try:
            self._loop(log, bar, t0)
            bar.close()
            if self._stop is not None:
                status = f"interrupted: {self._stop}"
                ck = self.write_checkpoint()
                log.warning("%s at step %d, t = %.6g s: checkpoint %s", self._stop,
                            self.steps, self.time, ck)
                raise RunInterrupted(self._stop, self.time, self.steps, ck)
            if self.writer is not None:
                self.write_checkpoint()
        except BlowUpError as err:
            bar.close()
            status = f"blow-up: {err}"
            log.error("%s", err)
            if self.writer is not None:
                self.writer.frame(self.steps, self.time, self.model.state,
                                  self.model.output_fields())
            raise
        except RunInterrupted:
            raise
        except BaseException as err:
            bar.close()
            status = f"interrupted: {type(err).__name__}"
            log.error("stopped by %s at step %d, t = %.6g s", type(err).__name__, self.steps,
                      self.time)
            raise
        finally:
            self._restore_signals(handlers)
            self._close(log, status, t0)
        if self.unconverged:
            warnings.warn(f"the pressure solve missed its tolerance in {self.unconverged} of "
                          f"{self.steps} steps (see diagnostics/cg_converged)",
                          ConvergenceWarning, stacklevel=2)
        return self

    def _open_writer(self, log):
        """The output file (new, or the restarted run's, truncated to its checkpoint),
        with the first frame of a new run; None without output."""
        if self.path is None:
            return None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self._resume is not None:
            o = self._resume.output
            log.info("restart from %s at step %d, t = %.6g s", self._resume.path,
                     self.steps, self.time)
            return HDF5Writer.resume(self.path, o["frames"], o["diagnostics"], o["probes"])
        writer = HDF5Writer(self.path, self.config, self.case, self.model.state.dim,
                            __version__, probes=self.probes)
        writer.frame(self.steps, self.time, self.model.state, self.model.output_fields())
        return writer

    def _loop(self, log, bar, t0):
        """Step to ``t_end`` (or a stop request), with the output of every step."""
        frame_stats = []
        while self.time < self.t_end - 1e-12:
            dt = self.model.time_step()
            info = self.model.step(dt)
            self.time += dt
            self.steps += 1
            self.steps_run += 1
            self.cg_iterations += info.solve.iterations
            frame_stats.append(info)
            self._log_step(log, info)
            self.model.check_health(self.steps, self.time)
            if not self.probes.empty and self.time >= self.next_probe - 1e-12:
                self._sample_probes()
            if self.writer is not None:
                with self.model.phase("output"):
                    if self._write_step(info, dt):
                        self._log_frame(log, frame_stats, time.perf_counter() - t0)
                        frame_stats = []
            bar.update(self.time, self.steps, dt, info.solve.iterations,
                       self.model.state.n)
            if self._stop is not None:
                break

    def _log_step(self, log, info):
        if not info.solve.converged:
            self.unconverged += 1
            log.warning("step %d, t = %.6g s: CG stopped after %d iterations at residual "
                        "%.3g (tolerance missed)", self.steps, self.time,
                        info.solve.iterations, info.solve.residual)
        if info.n_removed:
            log.info("step %d: %d particles left through an outflow", self.steps,
                     info.n_removed)

    def _write_step(self, info, dt) -> bool:
        """The step's diagnostics, and a frame and a checkpoint when due; whether a
        frame was written."""
        w = self.writer
        w.log(time=self.time, dt=dt, cg_iterations=info.solve.iterations,
              cg_residual=info.solve.residual, cg_converged=int(info.solve.converged),
              n_unknowns=info.n_unknowns, n_surface=info.n_surface,
              n_particles=self.model.state.n, removed=info.n_removed)
        framed = self.time >= self.next_output - 1e-12 or self.time >= self.t_end - 1e-12
        if framed:
            w.frame(self.steps, self.time, self.model.state, self.model.output_fields())
            self.next_output = _advance(self.next_output, self.output_interval, self.time)
        if self.time >= self.next_checkpoint - 1e-12:
            self.next_checkpoint = _advance(self.next_checkpoint, self.checkpoint_interval,
                                            self.time)
            self.write_checkpoint()
        return framed

    def _close(self, log, status, t0):
        self.wall_time = time.perf_counter() - t0
        if self.writer is not None:
            self.writer.close(status)
        log.info("%s after %d steps, t = %.6g s, wall %.1f s", status, self.steps,
                 self.time, self.wall_time)
        for h in list(log.handlers):
            h.close()
            log.removeHandler(h)

    @property
    def mean_cg_iterations(self) -> float:
        """CG iterations per step over the steps this process took."""
        return self.cg_iterations / max(self.steps_run, 1)

    def request_stop(self, reason: str = "stop requested"):
        """Stop after the current step, as Ctrl-C does (checkpoint written)."""
        self._stop = reason

    # -- helpers ---------------------------------------------------------------------------
    def _sample_probes(self):
        sample = self.probes.sample_all(self.model.state)
        if self.writer is not None:
            self.writer.probe(self.time, *sample)
        self.next_probe = _advance(self.next_probe, self.probes.interval, self.time)

    def _catch_signals(self):
        """Ctrl-C and SIGTERM set a flag; the loop stops after the step. A second Ctrl-C
        interrupts at once."""
        if threading.current_thread() is not threading.main_thread():
            return None

        def handler(signum, frame):
            name = signal.Signals(signum).name
            if self._stop is not None and signum == signal.SIGINT:
                raise KeyboardInterrupt
            self._stop = name

        old = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, handler)
        return old

    @staticmethod
    def _restore_signals(old):
        for sig, h in (old or {}).items():
            signal.signal(sig, h)

    def _open_log(self):
        log = logging.getLogger(f"mpsimplicit.run.{id(self)}")
        log.setLevel(logging.INFO)
        log.propagate = False
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            h = logging.FileHandler(self.log_path, mode="a" if self._resume else "w")
            h.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
            log.addHandler(h)
            if self._resume is None:
                log.info("case %s, %d particles, t_end = %g s, output every %g s -> %s",
                         self.case, self.model.state.n, self.t_end, self.output_interval,
                         self.path)
                log.info("config %s", self.config)
        else:
            log.addHandler(logging.NullHandler())
        return log

    def _log_frame(self, log, stats, wall):
        if not stats:
            return
        its = [s.solve.iterations for s in stats]
        dts = [s.dt for s in stats]
        log.info("frame %d: t = %.6g s, step %d, %d steps, dt %.3e..%.3e s, CG mean %.1f "
                 "max %d, residual max %.2e, %d particles, wall %.1f s",
                 self.writer.frames - 1, self.time, self.steps, len(stats), min(dts),
                 max(dts), sum(its) / len(its), max(its),
                 max(s.solve.residual for s in stats), self.model.state.n, wall)
        leaked = self.model.boundaries.counters().get("particles_leaked", 0)
        if leaked > self._leaked_logged:
            log.warning("%d fluid particle(s) went through a wall so far (removed; "
                        "particles_leaked in the summary): a smaller cfl keeps them in",
                        leaked)
            self._leaked_logged = leaked


def _advance(next_t: float, interval: float, now: float) -> float:
    """The next event time after ``now`` on the grid ``next_t + k interval``."""
    if interval <= 0:
        return now
    return next_t + interval * max(1, int((now - next_t) // interval) + 1)
