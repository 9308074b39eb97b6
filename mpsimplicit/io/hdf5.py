"""HDF5 output: one file per run holding every output step (layout in docs/output-format.md).

The file is flushed after every frame and a frame is marked ``complete`` only once its data
is on disk, so a run that is killed (even with SIGKILL) leaves a file that opens and holds
every frame up to the last flush; the reader skips a frame that was being written. An XDMF
file beside it (``<name>.xdmf``) lets ParaView open the time series.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

import h5py
import numpy as np

from ..particles import KIND_NAMES

FORMAT = "mpsimplicit"
FORMAT_VERSION = 2
DIAGNOSTICS = {  # name: (dtype, unit, meaning)
    "time": ("f8", "s", "time after the step"),
    "dt": ("f8", "s", "time step"),
    "cg_iterations": ("i4", "-", "CG iterations of the pressure solve"),
    "cg_residual": ("f8", "-", "||b - A p|| / ||b|| after the solve"),
    "cg_converged": ("i1", "-", "1 if CG met its tolerance"),
    "n_unknowns": ("i4", "-", "PPE unknowns"),
    "n_surface": ("i4", "-", "free-surface particles"),
    "n_particles": ("i4", "-", "particles after the step"),
    "removed": ("i4", "-", "particles removed by outflow in the step"),
}


class HDF5Writer:
    """Writes frames, per-step diagnostics and probe samples to ``path``.

    ``probes`` (a :class:`mpsimplicit.probes.Probes`, optional) fixes the probe layout.
    :meth:`resume` reopens a file to continue a restarted run.
    """

    def __init__(self, path, config: dict, case: str, dim: int, version: str, probes=None):
        from pathlib import Path

        self.path = Path(path)
        self.dim = dim
        self._xdmf_frames = []
        self.f = h5py.File(path, "w")
        a = self.f.attrs
        a["format"] = FORMAT
        a["format_version"] = FORMAT_VERSION
        a["package_version"] = version
        a["case"] = case
        a["dimension"] = dim
        a["config"] = json.dumps(config, sort_keys=True)
        a["status"] = "running"
        kinds = self.f.create_group("kinds")
        for code, name in KIND_NAMES.items():
            kinds.attrs[name] = code
        self.f.create_group("steps")
        diag = self.f.create_group("diagnostics")
        for name, (dtype, unit, meaning) in DIAGNOSTICS.items():
            ds = diag.create_dataset(name, shape=(0,), maxshape=(None,), dtype=dtype,
                                     chunks=(4096,))
            ds.attrs["unit"] = unit
            ds.attrs["meaning"] = meaning
        pg = self.f.create_group("probes")
        pp = np.zeros((0, dim)) if probes is None else probes.pressure_points
        gp = np.zeros((0, dim - 1)) if probes is None else probes.gauge_points
        pg.attrs["pressure_points"] = pp
        pg.attrs["gauge_points"] = gp
        pg.attrs["radius"] = 0.0 if probes is None else probes.radius
        for name, width, unit, meaning in (
                ("time", None, "s", "sample time"),
                ("pressure", len(pp), "Pa", "kernel-averaged pressure at each probe point"),
                ("level", len(gp), "m", "water level (surface elevation) at each gauge")):
            if width == 0:       # no such probes: an empty, fixed dataset
                ds = pg.create_dataset(name, shape=(0, 0), dtype="f8")
            else:
                shape, maxshape, chunks = (((0,), (None,), (1024,)) if width is None else
                                           ((0, width), (None, width), (1024, width)))
                ds = pg.create_dataset(name, shape=shape, maxshape=maxshape, dtype="f8",
                                       chunks=chunks)
            ds.attrs["unit"] = unit
            ds.attrs["meaning"] = meaning
        self._buffer = {k: [] for k in DIAGNOSTICS}
        self._probe_buffer = []
        self.frames = 0
        self.f.flush()

    @classmethod
    def resume(cls, path, frames: int, diagnostics: int, probe_samples: int):
        """Reopen ``path`` to continue a run from a checkpoint that saw ``frames`` frames,
        ``diagnostics`` diagnostic rows and ``probe_samples`` probe samples: anything written
        after the checkpoint is dropped, so the continued file equals an uninterrupted one."""
        from pathlib import Path

        self = cls.__new__(cls)
        self.path = Path(path)
        self.f = h5py.File(path, "r+")
        if self.f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path} is not an mpsimplicit output file")
        self.dim = int(self.f.attrs["dimension"])
        steps = self.f["steps"]
        names = sorted(steps)
        if len(names) < frames:
            raise ValueError(f"{path} holds {len(names)} frames but the checkpoint expects "
                             f"{frames}: it is not the output of the checkpointed run")
        for name in names[frames:]:
            del steps[name]
        for ds in self.f["diagnostics"].values():
            ds.resize((diagnostics,))
        for ds in self.f["probes"].values():
            if ds.maxshape[0] is None:
                ds.resize((probe_samples,) + ds.shape[1:])
        self.f.attrs["status"] = "running"
        self._buffer = {k: [] for k in DIAGNOSTICS}
        self._probe_buffer = []
        self.frames = frames
        self._xdmf_frames = [_xdmf_entry(steps[n]) for n in sorted(steps)]
        self.f.flush()
        return self

    @property
    def diagnostic_rows(self) -> int:
        """Diagnostic rows logged so far (written or buffered)."""
        return self.f["diagnostics"]["time"].shape[0] + len(self._buffer["time"])

    @property
    def probe_samples(self) -> int:
        return self.f["probes"]["time"].shape[0] + len(self._probe_buffer)

    def log(self, **values):
        """Buffer one row of per-step diagnostics (written at the next frame or flush)."""
        for k in DIAGNOSTICS:
            self._buffer[k].append(values[k])

    def probe(self, t: float, pressure: np.ndarray, level: np.ndarray):
        """Buffer one probe sample (written at the next frame or flush)."""
        self._probe_buffer.append((t, pressure, level))

    def _flush_log(self):
        diag = self.f["diagnostics"]
        n = len(self._buffer["time"])
        if n:
            for k, vals in self._buffer.items():
                ds = diag[k]
                ds.resize((ds.shape[0] + n,))
                ds[-n:] = np.asarray(vals, dtype=ds.dtype)
                vals.clear()
        n = len(self._probe_buffer)
        if n:
            pg = self.f["probes"]
            for j, name in enumerate(("time", "pressure", "level")):
                ds = pg[name]
                if ds.ndim == 2 and ds.shape[1] == 0:
                    continue
                ds.resize((ds.shape[0] + n,) + ds.shape[1:])
                ds[-n:] = np.array([row[j] for row in self._probe_buffer],
                                   dtype=float).reshape((n,) + ds.shape[1:])
            self._probe_buffer.clear()

    def flush(self):
        """Write the buffered rows and flush the file."""
        self._flush_log()
        self.f.flush()

    def frame(self, step: int, t: float, state, extra: dict | None = None):
        """Write one output step, flush the file, mark the frame complete, update the XDMF."""
        g = self.f["steps"].create_group(f"{self.frames:06d}")
        g.attrs["time"] = t
        g.attrs["step"] = step
        g.create_dataset("x", data=state.x).attrs["unit"] = "m"
        g.create_dataset("u", data=state.u).attrs["unit"] = "m/s"
        g.create_dataset("p", data=state.p).attrs["unit"] = "Pa"
        g.create_dataset("kind", data=state.kind)
        g.create_dataset("id", data=state.id)
        for name, arr in (extra or {}).items():
            g.create_dataset(name, data=arr)
        self.frames += 1
        self._flush_log()
        self.f.flush()
        g.attrs["complete"] = 1        # only now: a reader skips a half-written frame
        self.f.flush()
        self._xdmf_frames.append(_xdmf_entry(g))
        self._write_xdmf()

    def _write_xdmf(self):
        from .xdmf import write_xdmf

        write_xdmf(self.path.with_suffix(".xdmf"), self.path.name, self._xdmf_frames,
                   self.dim)

    def close(self, status: str = "finished"):
        if self.f.id.valid:
            self._flush_log()
            self.f.attrs["status"] = status
            self.f.close()


def _xdmf_entry(g) -> dict:
    """What the XDMF file needs to know about a frame group."""
    fields = {k: (g[k].shape, g[k].dtype) for k in g if k != "x"}
    return {"path": g.name, "time": float(g.attrs["time"]), "n": int(g["x"].shape[0]),
            "fields": fields}


@dataclass
class Frame:
    """One output step: arrays as in the file, plus its time and step number; ``fields``
    holds any model fields written beside the standard ones (e.g. ``nu_t``)."""

    time: float
    step: int
    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    kind: np.ndarray
    id: np.ndarray
    fields: dict = None


class Results:
    """Reader for an output file: ``len(results)``, ``results[k]`` -> :class:`Frame`,
    ``results.times``, ``results.config``, ``results.diagnostics``."""

    def __init__(self, path):
        self.path = str(path)
        with h5py.File(path, "r", locking=False) as f:
            if f.attrs.get("format") != FORMAT:
                raise ValueError(f"{path} is not an mpsimplicit output file")
            self.config = json.loads(f.attrs["config"])
            self.case = str(f.attrs["case"])
            self.status = str(f.attrs["status"])
            self.dimension = int(f.attrs["dimension"])
            self.package_version = str(f.attrs["package_version"])
            self.format_version = int(f.attrs.get("format_version", 1))
            steps = f["steps"]
            self._names = [k for k in sorted(steps)
                           if self.format_version < 2 or "complete" in steps[k].attrs]
            self.times = np.array([steps[k].attrs["time"] for k in self._names])
            self.diagnostics = {k: f["diagnostics"][k][()] for k in f["diagnostics"]}
            self.probes = None
            if "probes" in f:
                pg = f["probes"]
                self.probes = {"time": pg["time"][()], "pressure": pg["pressure"][()],
                               "level": pg["level"][()],
                               "pressure_points": pg.attrs["pressure_points"][()],
                               "gauge_points": pg.attrs["gauge_points"][()],
                               "radius": float(pg.attrs["radius"])}

    def __len__(self):
        return len(self._names)

    @staticmethod
    def _frame(g) -> Frame:
        std = ("x", "u", "p", "kind", "id")
        return Frame(float(g.attrs["time"]), int(g.attrs["step"]), g["x"][()], g["u"][()],
                     g["p"][()], g["kind"][()], g["id"][()],
                     {k: g[k][()] for k in g if k not in std})

    def at(self, t: float) -> Frame:
        """The frame nearest to time ``t`` [s]."""
        if not len(self):
            raise ValueError(f"{self.path} holds no complete frame")
        return self[int(np.argmin(np.abs(self.times - t)))]

    def __getitem__(self, k) -> Frame:
        with h5py.File(self.path, "r", locking=False) as f:
            return self._frame(f["steps"][self._names[k]])

    def __iter__(self):
        with h5py.File(self.path, "r", locking=False) as f:   # one open for all frames
            for name in self._names:
                yield self._frame(f["steps"][name])


def read(path) -> Results:
    """Open an output file for reading."""
    return Results(path)
