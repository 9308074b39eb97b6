"""Restart checkpoints: the complete state of a run in one HDF5 file.

A checkpoint holds every particle array, the time, the step count, the output and probe
schedule, the counts of what the output file held at that moment, and each model's own
state (:meth:`mpsimplicit.model.Model.checkpoint_state`), including the positions the
neighbour list was built at, so a restarted run repeats the uninterrupted one bit for bit.
It is written to a temporary file and renamed over the old one, so a kill while writing
leaves the previous checkpoint intact.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..parameters import ConfigError

FORMAT = "mpsimplicit-checkpoint"
FORMAT_VERSION = 2
STATE_ARRAYS = ("x", "u", "p", "kind", "id", "dummy_source", "phase")


@dataclass
class Checkpoint:
    """What :func:`read_checkpoint` returns."""

    path: Path
    case: str
    config: dict
    time: float
    steps: int
    schedule: dict          # next_output, next_probe, next_checkpoint [s]
    output: dict            # file (name beside the checkpoint), frames, diagnostics, probes
    counters: dict          # unconverged solves, ...
    state: dict             # particle arrays
    model: dict             # Model.checkpoint_state()
    package_version: str


def write_checkpoint(path, *, case, config, time, steps, schedule, output, counters, state,
                     model_state, package_version):
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with h5py.File(tmp, "w") as f:
        a = f.attrs
        a["format"] = FORMAT
        a["format_version"] = FORMAT_VERSION
        a["package_version"] = package_version
        a["case"] = case
        a["config"] = json.dumps(config, sort_keys=True)
        a["time"] = time
        a["steps"] = steps
        for group, values in (("schedule", schedule), ("output", output),
                              ("counters", counters)):
            g = f.create_group(group)
            for k, v in values.items():
                g.attrs[k] = v
        g = f.create_group("state")
        for k in STATE_ARRAYS:
            g.create_dataset(k, data=getattr(state, k))
        fields = g.create_group("fields")
        for k, v in state.fields.items():
            fields.create_dataset(k, data=v).attrs["fill"] = state.fill[k]
        g = f.create_group("model")
        for k, v in model_state.items():
            if v is None:
                continue
            g.create_dataset(k, data=np.asarray(v))
    os.replace(tmp, path)
    return path


def read_checkpoint(path) -> Checkpoint:
    path = Path(path)
    try:
        f = h5py.File(path, "r", locking=False)
    except OSError as err:
        raise ConfigError(f"cannot open checkpoint {str(path)!r}: {err}") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise ConfigError(f"{path} is not an mpsimplicit checkpoint (use the "
                              f"*.checkpoint.h5 file written beside the output)")
        grp = lambda name: {k: _scalar(v) for k, v in f[name].attrs.items()}  # noqa: E731
        return Checkpoint(path, str(f.attrs["case"]), json.loads(f.attrs["config"]),
                          float(f.attrs["time"]), int(f.attrs["steps"]), grp("schedule"),
                          grp("output"), grp("counters"),
                          _state(f["state"]),
                          {k: f["model"][k][()] for k in f["model"]},
                          str(f.attrs["package_version"]))


def _state(g) -> dict:
    """The particle arrays of a checkpoint's state group, as ``ParticleState`` takes them
    (the physics models' fields under ``fields``; version 1 files have none)."""
    out = {k: g[k][()] for k in STATE_ARRAYS if k in g}
    fields = g["fields"] if "fields" in g else {}
    out["fields"] = {k: fields[k][()] for k in fields}
    out["fill"] = {k: float(fields[k].attrs.get("fill", 0.0)) for k in fields}
    return out


def _scalar(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v
