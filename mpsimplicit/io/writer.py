"""The output writer: frames, per-step diagnostics and probe samples of a run, at a cost per
frame that does not grow with the run (layout in docs/output-format.md).

Every frame is its own small HDF5 file in ``NAME.frames/``, written under a temporary name
and renamed when complete. The main file ``NAME.h5`` holds the attributes and three
extendable tables: the frames (time, step, particles), the diagnostics (one row a step) and
the probe samples. It is kept as two copies, ``NAME.frames/.main-a.h5`` and ``.main-b.h5``,
and ``NAME.h5`` is a hard link to one of them. At each frame (or flush) the rows recorded
since the last one are appended, in place, to the copy ``NAME.h5`` does not point at; that
copy is closed and then becomes ``NAME.h5`` by an atomic rename of a new link. The other
copy is brought up to date at the next commit, one frame later, so a reader that opened
``NAME.h5`` has a frame's time before its file changes. A kill at any moment (SIGKILL
included) can only break the copy being appended to, never the one ``NAME.h5`` names:
``NAME.h5`` always opens and lists complete frames. A restart rebuilds both copies from
``NAME.h5``; a finished run leaves ``NAME.h5`` alone (the copies' names are removed).

Tables, not one dataset per quantity, and no link per frame: an append then touches three
chunk indexes, whose size HDF5 grows in a few steps, not a link heap whose blocks double
with the run, so a frame's bytes stay flat.

Where hard links are refused (some network or FAT file systems), ``NAME.h5`` becomes a copy
of the appended file instead: the same guarantee, at a cost that grows with the file.
"""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import h5py
import numpy as np

from ..particles import KIND_NAMES
from .hdf5 import (DIAGNOSTICS, FORMAT, FORMAT_VERSION, FRAME_FIELDS, PROBE_CHANNELS,
                   PROBE_TIME, channel_shapes, probe_layout, read_series)
from .xdmf import append_xdmf, write_xdmf

#: rows per chunk of the tables: a commit rewrites the chunks it touches, and fewer,
#: larger chunks keep HDF5's chunk index from growing a level during a run
CHUNK_ROWS = 256
#: HDF5 1.10's file format (HDF5 >= 1.10 reads it): its chunk index, an extensible array,
#: writes about half the bytes per append of the 1.8 format's B-tree
LIBVER = ("v110", "v110")


class _Rows:
    """Rows of one table recorded since the last commit, in a numpy buffer that doubles
    when full: memory bounded by the longest stretch between commits."""

    def __init__(self, dtype):
        self.a = np.empty(64, dtype)
        self.n = 0

    def add(self, row):
        if self.n == len(self.a):
            self.a = np.concatenate([self.a, np.empty_like(self.a)])
        self.a[self.n] = row
        self.n += 1

    def peek(self) -> np.ndarray:
        """A copy of the rows recorded so far (they stay recorded until :meth:`clear`)."""
        return self.a[:self.n].copy()

    def clear(self):
        self.n = 0


class HDF5Writer:
    """Writes frames, per-step diagnostics and probe samples of a run (see the module's
    docstring for how a kill at any moment leaves a readable ``NAME.h5``).

    ``probes`` (a :class:`mpsimplicit.probes.Probes`, optional) fixes the probe layout.
    :meth:`resume` reopens a run to continue it from a checkpoint.
    """

    def __init__(self, path, config: dict, case: str, dim: int, version: str, probes=None):
        self.path = Path(path)
        attrs = {"format": FORMAT, "format_version": FORMAT_VERSION,
                 "package_version": version, "case": case, "dimension": dim,
                 "config": json.dumps(config, sort_keys=True), "status": "running"}
        pressure = (np.zeros((0, dim)) if probes is None
                    else np.asarray(probes.pressure_points, float))
        gauges = (np.zeros((0, dim - 1)) if probes is None
                  else np.asarray(probes.gauge_points, float))
        layout = {"pressure_points": pressure, "gauge_points": gauges,
                  "radius": 0.0 if probes is None else float(probes.radius),
                  "front_gauge": getattr(probes, "front_gauge", "none"),
                  "sensors": json.dumps([] if probes is None else probes.sensors.specs),
                  "wall_loads": json.dumps([] if probes is None else probes.loads.specs)}
        self._start(attrs, layout, frames=0, clear=True)
        self._write_copies({})
        write_xdmf(self.path.with_suffix(".xdmf"), [], dim)

    def _start(self, attrs, layout, frames, clear):
        self.dim = int(attrs["dimension"])
        self.frames_dir = self.path.with_name(self.path.stem + ".frames")
        attrs["frames_folder"] = self.frames_dir.name
        self.attrs, self.layout = attrs, layout
        if clear:         # a new run over an old one: its main file goes before its frames
            self.path.unlink(missing_ok=True)
            if self.frames_dir.exists():
                shutil.rmtree(self.frames_dir)
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        self.copies = [self.frames_dir / ".main-a.h5", self.frames_dir / ".main-b.h5"]
        shapes = channel_shapes(layout, self.dim)
        self.dtypes = {"frames": np.dtype([(k, dt) for k, (dt, _, _)
                                           in FRAME_FIELDS.items()]),
                       "diagnostics": np.dtype([(k, dt) for k, (dt, _, _)
                                                in DIAGNOSTICS.items()]),
                       "probes/samples": np.dtype(
                           [("time", "f8")] + [(k, "f8", shapes[k]) for k, *_ in PROBE_CHANNELS
                                               if np.prod(shapes[k])])}
        self._rows = {k: _Rows(dt) for k, dt in self.dtypes.items()}
        self._lag = None             # the last commit, not yet in the copy appended next
        self._target = 0             # which copy the next commit appends to
        self._dirty = False          # a commit to the target failed part-way
        self._counts = {"frames": frames, "diagnostics": 0, "probes/samples": 0}
        self._open = True

    def _write_copies(self, tables):
        """Both copies created holding ``tables`` (name: rows); ``NAME.h5`` points at the
        first."""
        for c in self.copies:
            c.unlink(missing_ok=True)
        _create(self.copies[0], self.attrs, self.layout, self.dtypes, tables)
        shutil.copyfile(self.copies[0], self.copies[1])
        self._point_at(self.copies[0])
        self._target = 1
        for k, rows in tables.items():
            self._counts[k] = len(rows)

    @property
    def frames(self) -> int:
        return self._counts["frames"]

    @property
    def diagnostic_rows(self) -> int:
        """Diagnostic rows logged so far."""
        return self._counts["diagnostics"]

    @property
    def probe_samples(self) -> int:
        return self._counts["probes/samples"]

    @classmethod
    def resume(cls, path, frames: int, diagnostics: int, probe_samples: int):
        """Reopen the run written to ``path`` to continue from a checkpoint that saw
        ``frames`` frames, ``diagnostics`` diagnostic rows and ``probe_samples`` probe
        samples: anything written after the checkpoint is dropped, so the continued output
        equals an uninterrupted run's. Reads files of format versions 2 and 3."""
        self = cls.__new__(cls)
        self.path = Path(path)
        with h5py.File(path, "r", locking=False) as f:
            if f.attrs.get("format") != FORMAT:
                raise ValueError(f"{path} is not an mpsimplicit output file")
            attrs = {k: (v.item() if isinstance(v, np.generic) else v)
                     for k, v in f.attrs.items()}
            attrs.update(format_version=FORMAT_VERSION, status="running")
            layout = probe_layout(f["probes"])
            diag, probe, n_frames = read_series(f)
        if n_frames < frames:
            raise ValueError(f"{path} holds {n_frames} frames but the checkpoint expects "
                             f"{frames}: it is not the output of the checkpointed run")
        self._start(attrs, layout, frames, clear=False)
        names = [f"{k:06d}" for k in range(frames)]
        entries = list(self._frame_entries(names))
        tables = {"frames": np.array([(e["time"], e["step"], e["n"]) for e in entries],
                                     self.dtypes["frames"]).reshape(-1),
                  "diagnostics": _table(self.dtypes["diagnostics"], diag, diagnostics),
                  "probes/samples": _table(self.dtypes["probes/samples"], probe,
                                           probe_samples)}
        self._write_copies(tables)
        write_xdmf(self.path.with_suffix(".xdmf"), entries, self.dim)
        # only now that NAME.h5 and the XDMF list the kept frames alone
        for extra in sorted(self.frames_dir.glob("[0-9]*.h5"))[frames:]:
            extra.unlink()
        for torn in self.frames_dir.glob("*.tmp"):        # a frame a kill cut short
            torn.unlink()
        return self

    def _frame_entries(self, names):
        """The XDMF entries of existing frames, read one file at a time."""
        for name in names:
            with h5py.File(self.frames_dir / f"{name}.h5", "r", locking=False) as g:
                yield _xdmf_entry(g, name, self.frames_dir.name)

    def log(self, **values):
        """Record one row of per-step diagnostics (on disk at the next frame or flush)."""
        self._rows["diagnostics"].add(tuple(values[k] for k in DIAGNOSTICS))
        self._counts["diagnostics"] += 1

    def probe(self, t: float, pressure: np.ndarray, level: np.ndarray,
              front: np.ndarray = (), sensor: np.ndarray = (), force: np.ndarray = (),
              moment: np.ndarray = ()):
        """Record one probe sample (on disk at the next frame or flush)."""
        values = dict(zip((k for k, *_ in PROBE_CHANNELS),
                          (pressure, level, front, sensor, force, moment)))
        dtype = self.dtypes["probes/samples"]
        row = np.zeros((), dtype)
        row["time"] = t
        for k in dtype.names[1:]:
            row[k] = np.asarray(values[k], float).reshape(dtype[k].shape)
        self._rows["probes/samples"].add(row)
        self._counts["probes/samples"] += 1

    def flush(self):
        """Put everything recorded so far on disk."""
        if any(r.n for r in self._rows.values()):
            self._commit()

    def frame(self, step: int, t: float, state, extra: dict | None = None):
        """Write one output frame (its own file, renamed into place when complete), then
        commit it and the rows since the last commit to the main file, and append it to
        the XDMF."""
        name = f"{self.frames:06d}"
        final = self.frames_dir / f"{name}.h5"
        tmp = final.with_name(final.name + ".tmp")
        with h5py.File(tmp, "w") as g:
            g.attrs["time"] = t
            g.attrs["step"] = step
            g.create_dataset("x", data=state.x).attrs["unit"] = "m"
            g.create_dataset("u", data=state.u).attrs["unit"] = "m/s"
            g.create_dataset("p", data=state.p).attrs["unit"] = "Pa"
            g.create_dataset("kind", data=state.kind)
            g.create_dataset("id", data=state.id)
            for key, arr in (extra or {}).items():
                g.create_dataset(key, data=arr)
            g.attrs["complete"] = 1
            entry = _xdmf_entry(g, name, self.frames_dir.name)
        os.replace(tmp, final)
        self._rows["frames"].add((t, step, state.n))
        self._counts["frames"] += 1
        self._commit()
        append_xdmf(self.path.with_suffix(".xdmf"), entry, self.dim)

    def _commit(self):
        """Append what was recorded since the last commit (and the last commit, which this
        copy has not seen) to the copy ``NAME.h5`` does not name, then point ``NAME.h5``
        at it. The rows are let go only then: a commit that fails part-way (an error, a
        second Ctrl-C) marks its copy, and the next commit starts that copy afresh from
        the other, complete one, with every row not yet committed."""
        new = {"status": self.attrs["status"],
               "rows": {k: r.peek() for k, r in self._rows.items()}}
        target = self.copies[self._target]
        if self._dirty:
            _replace_with_copy(self.copies[1 - self._target], target)
            self._lag = None
        self._dirty = True
        with h5py.File(target, "r+", locking=False, libver=LIBVER) as f:
            for commit in (self._lag, new):
                if commit is not None:
                    f.attrs["status"] = commit["status"]
                    for k, rows in commit["rows"].items():
                        _append(f[k], rows)
        self._point_at(target)
        self._dirty = False
        for r in self._rows.values():
            r.clear()
        self._lag, self._target = new, 1 - self._target

    def _point_at(self, copy: Path):
        """``NAME.h5`` becomes ``copy`` in one rename."""
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.unlink(missing_ok=True)
        try:
            os.link(copy, tmp)
        except OSError:
            shutil.copyfile(copy, tmp)
        os.replace(tmp, self.path)

    def close(self, status: str = "finished"):
        """Commit the rest with the run's final status; ``NAME.h5`` is then the only name
        of the main file."""
        if self._open:
            self.attrs["status"] = status
            self._commit()
            for c in self.copies:
                c.unlink(missing_ok=True)
            self._open = False


def _replace_with_copy(src: Path, dst: Path):
    """``dst`` becomes a copy of ``src`` as a new file (renamed over ``dst``), so a file
    that shares ``dst``'s old inode, ``NAME.h5`` among them, is never written."""
    tmp = dst.with_name(dst.name + ".tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def _table(dtype, columns: dict, rows: int) -> np.ndarray:
    """The first ``rows`` rows of ``columns`` (name: array) as a table of ``dtype``."""
    n = min([rows] + [len(v) for v in columns.values()])
    out = np.zeros(n, dtype)
    for k in dtype.names:
        out[k] = np.asarray(columns[k][:n]).reshape(out[k].shape)
    return out


def _create(path, attrs, layout, dtypes, tables):
    """A main file with ``attrs``, the probe ``layout`` and the extendable tables of
    ``dtypes``, holding ``tables`` (name: rows)."""
    with h5py.File(path, "w", libver=LIBVER) as f:
        for k, v in attrs.items():
            f.attrs[k] = v
        kinds = f.create_group("kinds")
        for code, kname in KIND_NAMES.items():
            kinds.attrs[kname] = code
        pg = f.create_group("probes")
        for k, v in layout.items():
            pg.attrs[k] = v
        docs = {"frames": {k: (u, m) for k, (_, u, m) in FRAME_FIELDS.items()},
                "diagnostics": {k: (u, m) for k, (_, u, m) in DIAGNOSTICS.items()},
                "probes/samples": {"time": PROBE_TIME,
                                   **{k: (u, m) for k, u, m in PROBE_CHANNELS}}}
        for name, dtype in dtypes.items():
            ds = f.create_dataset(name, shape=(0,), maxshape=(None,), dtype=dtype,
                                  chunks=(CHUNK_ROWS,))
            ds.attrs["units"] = json.dumps({k: docs[name][k][0] for k in dtype.names})
            ds.attrs["meanings"] = json.dumps({k: docs[name][k][1] for k in dtype.names})
            _append(ds, tables.get(name, ()))


def _append(ds, rows):
    if len(rows):
        n = ds.shape[0]
        ds.resize(n + len(rows), axis=0)
        ds[n:] = rows


def _xdmf_entry(g, name: str, folder: str) -> dict:
    """What the XDMF needs to know about a frame file."""
    fields = {k: (g[k].shape, g[k].dtype) for k in g if k != "x"}
    return {"name": name, "file": f"{folder}/{name}.h5", "path": "/",
            "time": float(g.attrs["time"]), "step": int(g.attrs["step"]),
            "n": int(g["x"].shape[0]), "fields": fields}
