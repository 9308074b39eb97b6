"""Point measurements during a run: pressure probes and water-level gauges.

Pressure probe at a point ``x_p``: the kernel average of the pressure of fluid and wall
particles (dummy layers excluded),

    p(x_p) = sum_j w_j p_j / sum_j w_j,   w_j = (1 - |x_j - x_p| / R)^3  for |x_j - x_p| < R,

with ``R = probe_radius * l0``; NaN when no particle is within ``R`` (a dry probe).

Water-level gauge at a horizontal position: the top of the connected fluid above it, i.e.
``y + l0/2`` of the highest fluid particle within ``l0`` (horizontally) of the gauge that has
at least 3 fluid neighbours within ``2 l0`` (spray does not count, the same rule as the
surge front of the dam-break validation); NaN when the gauge is dry.

Front gauge along a direction (``front_gauge``, e.g. ``"+x"``): the coordinate of the
fluid's leading edge, the furthest fluid particle along that direction with at least 3
fluid neighbours within ``2 l0``; NaN without such a particle. Sampled every step
(``probe_interval = 0``), it times a surge to the step, not to the output frame.
"""
from __future__ import annotations

import numpy as np

from .parameters import ConfigError
from .particles import DUMMY, FLUID


class Probes:
    """Samples the configured probes and gauges of a run.

    Parameters
    ----------
    pressure_points : (P, d) positions [m]
    gauge_points : (G, d-1) horizontal positions [m]
    radius : averaging radius of the pressure probes [m]
    l0 : particle spacing [m]
    interval : time between samples [s] (0: every step)
    front : direction of the front gauge ("+x", "-y", ...; "none": no front gauge)
    """

    def __init__(self, pressure_points, gauge_points, radius: float, l0: float, dim: int,
                 interval: float = 0.0, front: str = "none"):
        self.pressure_points = _points(pressure_points, dim, "pressure_probes")
        self.gauge_points = _points(gauge_points, dim - 1, "level_gauges")
        self.radius, self.l0, self.dim, self.interval = radius, l0, dim, interval
        self.front_gauge = front
        self._front = _direction(front, dim)

    @classmethod
    def from_config(cls, config: dict, dim: int) -> "Probes":
        l0 = config["l0"]
        return cls(config.get("pressure_probes", []), config.get("level_gauges", []),
                   config.get("probe_radius", 2.0) * l0, l0, dim,
                   config.get("probe_interval", 0.0), config.get("front_gauge", "none"))

    @property
    def empty(self) -> bool:
        return (len(self.pressure_points) == 0 and len(self.gauge_points) == 0
                and self._front is None)

    def sample(self, state) -> tuple[np.ndarray, np.ndarray]:
        """``(pressure (P,), level (G,))`` of the current state."""
        return self.pressure(state), self.levels(state)

    def front(self, state) -> np.ndarray:
        """``(F,)``: the front gauge's coordinate (F = 1), or nothing without one."""
        if self._front is None:
            return np.zeros(0)
        axis, sign = self._front
        return np.array([leading_edge(state.x, state.kind, self.l0, axis, sign)])

    def pressure(self, state) -> np.ndarray:
        out = np.full(len(self.pressure_points), np.nan)
        if out.size == 0:
            return out
        use = state.kind != DUMMY
        x, p = state.x[use], state.p[use]
        R = self.radius
        for k, pt in enumerate(self.pressure_points):
            r = np.sqrt(((x - pt) ** 2).sum(axis=1))
            near = r < R
            if near.any():
                w = (1.0 - r[near] / R) ** 3
                out[k] = float(np.dot(w, p[near]) / w.sum())
        return out

    def levels(self, state) -> np.ndarray:
        out = np.full(len(self.gauge_points), np.nan)
        if out.size == 0:
            return out
        xf = state.x[state.kind == FLUID]
        l0 = self.l0
        for k, pt in enumerate(self.gauge_points):
            h = np.sqrt(((xf[:, :-1] - pt) ** 2).sum(axis=1))
            strip = np.flatnonzero(h <= l0)
            if strip.size == 0:
                continue
            near = xf[h <= 3.0 * l0]
            d2 = ((xf[strip, None, :] - near[None, :, :]) ** 2).sum(axis=2)
            count = (d2 < (2.0 * l0) ** 2).sum(axis=1) - 1
            ok = strip[count >= 3]
            if ok.size:
                out[k] = float(xf[ok, -1].max() + 0.5 * l0)
        return out


def leading_edge(x, kind, l0, axis: int = 0, sign: int = 1, min_neighbors: int = 3) -> float:
    """Coordinate ``axis`` of the furthest fluid particle along ``sign`` (+1 or -1) times
    that axis among those with at least ``min_neighbors`` fluid neighbours within ``2 l0``
    (lone spray does not count) [m]; NaN if there is none."""
    from scipy.spatial import cKDTree

    xf = x[kind == FLUID]
    if xf.shape[0] == 0:
        return float("nan")
    counts = cKDTree(xf).query_ball_point(xf, 2 * l0, return_length=True) - 1
    ok = counts >= min_neighbors
    if not ok.any():
        return float("nan")
    c = xf[ok, axis]
    return float(c.max() if sign > 0 else c.min())


def _direction(front: str, dim: int):
    """``(axis, sign)`` of a front gauge's direction, None for "none"."""
    if front == "none":
        return None
    if len(front) != 2 or front[0] not in "+-" or front[1] not in "xyz"[:dim]:
        raise ConfigError(f"front_gauge = {front!r}: use 'none' or a sign and an axis of "
                          f"this {dim}D case, one of "
                          + ", ".join(f"'{s}{a}'" for a in "xyz"[:dim] for s in "+-"))
    return "xyz".index(front[1]), 1 if front[0] == "+" else -1


def _points(points, dim, name) -> np.ndarray:
    arr = [list(p) if isinstance(p, (list, tuple, np.ndarray)) else [p] for p in points]
    for p in arr:
        if len(p) != dim:
            raise ConfigError(f"{name}: point {p} has {len(p)} coordinates; this case needs "
                              f"{dim} per point")
    return np.array(arr, dtype=float).reshape(len(arr), dim)


def write_csv(results, folder) -> list:
    """Write the probe samples of an output file (``mpsimplicit.read(path)``) as CSV:
    ``pressure_probes.csv`` (time, one column per probe, Pa), ``level_gauges.csv``
    (time, one column per gauge, m) and ``front_gauge.csv`` (time, the front's coordinate,
    m). Returns the files written."""
    from pathlib import Path

    pr = results.probes
    if pr is None or pr["time"].size == 0:
        raise ConfigError(f"{results.path} holds no probe samples (set pressure_probes, "
                          f"level_gauges or front_gauge in the case)")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, key, pts, unit in (("pressure_probes.csv", "pressure", "pressure_points", "Pa"),
                                 ("level_gauges.csv", "level", "gauge_points", "m")):
        values, points = pr[key], pr[pts]
        if len(points) == 0:
            continue
        cols = ["time_s"] + [f"{key}_{k}_at_" + "_".join(f"{c:g}" for c in pt) + f"_{unit}"
                             for k, pt in enumerate(points)]
        data = np.column_stack([pr["time"], values.reshape(len(pr["time"]), -1)])
        head = (f"# {results.path}: {key} samples; points (m): "
                + "; ".join(", ".join(f"{c:g}" for c in pt) for pt in points))
        path = folder / name
        with open(path, "w") as fh:
            fh.write(head + "\n" + ",".join(cols) + "\n")
            np.savetxt(fh, data, delimiter=",", fmt="%.9g")
        written.append(path)
    if pr.get("front_gauge", "none") != "none":
        path = folder / "front_gauge.csv"
        with open(path, "w") as fh:
            fh.write(f"# {results.path}: leading edge of the fluid along "
                     f"{pr['front_gauge']}\ntime_s,front_m\n")
            np.savetxt(fh, np.column_stack([pr["time"], pr["front"].reshape(-1)]),
                       delimiter=",", fmt="%.9g")
        written.append(path)
    return written
