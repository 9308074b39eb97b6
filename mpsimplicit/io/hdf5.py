"""HDF5 output: the file layout's names and the reader (layout in docs/output-format.md;
the writer is :mod:`mpsimplicit.io.writer`).

Frames live in ``<name>.frames/`` (one file each) and the main file lists them in its
``/frames`` table (version 3; versions 1-2 linked them under ``/steps``); a run that is
killed (even with SIGKILL) leaves a main file that opens and lists the frames committed
before. An XDMF file beside it (``<name>.xdmf``) lets ParaView open the time series.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..parameters import ConfigError

FORMAT = "mpsimplicit"
FORMAT_VERSION = 3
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

#: The probe samples' datasets in ``/probes``, in the order of a sample's columns:
#: (name, unit, meaning).
PROBE_CHANNELS = (
    ("pressure", "Pa", "kernel-averaged pressure at each probe point"),
    ("level", "m", "water level (surface elevation) at each gauge"),
    ("front", "m", "coordinate of the fluid's leading edge along the front gauge's direction"),
    ("sensor", "Pa", "wall pressure averaged over each pressure sensor's face"),
    ("force", "N (per unit width in 2D)", "force of the fluid on each wall-load group"),
    ("moment", "N m (per unit width in 2D)",
     "moment of that force about the group's moment_about point"),
)


#: the frames table of a version 3 main file: name: (dtype, unit, meaning)
FRAME_FIELDS = {
    "time": ("f8", "s", "simulated time of the frame"),
    "step": ("i8", "-", "time steps taken"),
    "n_particles": ("i8", "-", "particles in the frame"),
}
#: the probe samples' time column: (unit, meaning)
PROBE_TIME = ("s", "sample time")


def probe_layout(pg) -> dict:
    """The probe layout a main file's ``/probes`` group records in its attributes (the
    sensors and wall loads as JSON text; files older than them read as having none)."""
    return {"pressure_points": pg.attrs["pressure_points"][()],
            "gauge_points": pg.attrs["gauge_points"][()],
            "radius": float(pg.attrs["radius"]),
            "front_gauge": str(pg.attrs.get("front_gauge", "none")),
            "sensors": str(pg.attrs.get("sensors", "[]")),
            "wall_loads": str(pg.attrs.get("wall_loads", "[]"))}


def channel_shapes(layout, dim) -> dict:
    """Each probe channel's per-sample shape, from the probe layout's attributes."""
    loads = len(json.loads(layout["wall_loads"]))
    return {"pressure": (len(layout["pressure_points"]),),
            "level": (len(layout["gauge_points"]),),
            "front": (int(layout["front_gauge"] != "none"),),
            "sensor": (len(json.loads(layout["sensors"])),),
            "force": (loads, dim), "moment": (loads, 1 if dim == 2 else 3)}


def read_series(f) -> tuple[dict, dict, int]:
    """(diagnostics, probe samples, complete frames) of an open main file, the series as
    {name: array}; format versions 2 (a dataset per quantity, a link per frame) and 3
    (tables)."""
    if isinstance(f["diagnostics"], h5py.Dataset):
        d, s = f["diagnostics"][()], f["probes/samples"][()]
        return ({k: d[k] for k in d.dtype.names}, {k: s[k] for k in s.dtype.names},
                int(f["frames"].shape[0]))
    pg = f["probes"]
    probe = {k: pg[k][()] for k, *_ in PROBE_CHANNELS if k in pg and pg[k].size}
    probe["time"] = pg["time"][()]
    steps = f["steps"]
    frames = sum(1 for k in steps if "complete" in steps[k].attrs)
    return {k: f["diagnostics"][k][()] for k in f["diagnostics"]}, probe, frames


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
    ``results.times``, ``results.config``, ``results.diagnostics``, ``results.probes``.
    Reads format versions 1 to 3."""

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
            if self.format_version >= 3:
                self._folder = Path(self.path).parent / str(f.attrs["frames_folder"])
                self.times = f["frames"]["time"]
                self._names = [f"{k:06d}" for k in range(len(self.times))]
            else:
                steps = f["steps"]
                self._names = [k for k in sorted(steps)
                               if self.format_version < 2 or "complete" in steps[k].attrs]
                self.times = np.array([steps[k].attrs["time"] for k in self._names])
            self.diagnostics, probe, _ = (read_series(f) if "probes" in f else
                                          ({k: f["diagnostics"][k][()]
                                            for k in f["diagnostics"]}, None, 0))
            self.probes = None if probe is None else self._probes(f["probes"], probe)

    @staticmethod
    def _probes(pg, series) -> dict:
        # a channel with no probes reads as version 2 stored it: shape (0, 0)
        out = {k: series.get(k, np.zeros((0, 0))) for k, *_ in PROBE_CHANNELS}
        out["front"] = out["front"].reshape(-1) if out["front"].size else np.zeros(0)
        layout = probe_layout(pg)
        out.update(layout, time=series["time"], sensors=json.loads(layout["sensors"]),
                   wall_loads=json.loads(layout["wall_loads"]))
        return out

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
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        name = self._names[k]
        if self.format_version >= 3:
            with h5py.File(self._folder / f"{name}.h5", "r", locking=False) as g:
                return self._frame(g)
        with h5py.File(self.path, "r", locking=False) as f:
            return self._frame(f["steps"][name])

    def __iter__(self):
        if self.format_version >= 3:
            for k in range(len(self)):
                yield self[k]
            return
        with h5py.File(self.path, "r", locking=False) as f:   # one open for all frames
            for name in self._names:
                yield self._frame(f["steps"][name])


def read(path) -> Results:
    """Open an output file for reading."""
    return Results(path)


def open_output(path, need_frames: bool = False) -> Results:
    """:func:`read` for command-line use: an unreadable file (or, with ``need_frames``, one
    without a complete frame) is a ``ConfigError`` naming it."""
    try:
        res = read(path)
    except (OSError, ValueError) as err:
        raise ConfigError(f"cannot read output file {str(path)!r}: {err}") from None
    if need_frames and not len(res):
        raise ConfigError(f"{path} holds no complete frame yet")
    return res
