"""HDF5 output: one file per run holding every output step (layout in docs/output-format.md).

The file is flushed after every frame, so an interrupted run leaves a readable file.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

import h5py
import numpy as np

from ..particles import KIND_NAMES

FORMAT = "mpsimplicit"
FORMAT_VERSION = 1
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
    """Writes frames and per-step diagnostics to ``path``."""

    def __init__(self, path, config: dict, case: str, dim: int, version: str):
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
        self._buffer = {k: [] for k in DIAGNOSTICS}
        self.frames = 0

    def log(self, **values):
        """Buffer one row of per-step diagnostics (written at the next frame or close)."""
        for k in DIAGNOSTICS:
            self._buffer[k].append(values[k])

    def _flush_log(self):
        diag = self.f["diagnostics"]
        n = len(self._buffer["time"])
        if n:
            for k, vals in self._buffer.items():
                ds = diag[k]
                ds.resize((ds.shape[0] + n,))
                ds[-n:] = np.asarray(vals, dtype=ds.dtype)
                vals.clear()

    def frame(self, step: int, t: float, state, extra: dict | None = None):
        """Write one output step and flush the file."""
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

    def close(self, status: str = "finished"):
        if self.f.id.valid:
            self._flush_log()
            self.f.attrs["status"] = status
            self.f.close()


@dataclass
class Frame:
    """One output step: arrays as in the file, plus its time and step number."""

    time: float
    step: int
    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    kind: np.ndarray
    id: np.ndarray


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
            self._names = sorted(f["steps"].keys())
            self.times = np.array([f["steps"][k].attrs["time"] for k in self._names])
            self.diagnostics = {k: f["diagnostics"][k][()] for k in f["diagnostics"]}

    def __len__(self):
        return len(self._names)

    @staticmethod
    def _frame(g) -> Frame:
        return Frame(float(g.attrs["time"]), int(g.attrs["step"]), g["x"][()], g["u"][()],
                     g["p"][()], g["kind"][()], g["id"][()])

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
