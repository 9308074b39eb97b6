"""XDMF (version 2) description of an output file, so ParaView and VisIt open the time series.

One temporal collection of point clouds (``Polyvertex`` topology), one grid per frame,
pointing into the HDF5 file beside it: geometry from ``x`` (``XY`` in 2D, ``XYZ`` in 3D),
point attributes ``velocity`` (vector), ``pressure``, ``kind``, ``id`` and every model field
of the frame. Each frame's grid is appended in place (the closing tags rewritten after it), so
the cost of a frame does not grow with the run; a restart rewrites the whole file from the
frames it keeps.
"""
from __future__ import annotations

import os
from xml.sax.saxutils import quoteattr

import numpy as np

_NAMES = {"u": "velocity", "p": "pressure"}


def _number_type(dtype) -> tuple[str, int]:
    dtype = np.dtype(dtype)
    if dtype.kind == "f":
        return "Float", dtype.itemsize
    if dtype.kind == "u":
        return ("UChar" if dtype.itemsize == 1 else "UInt"), dtype.itemsize
    return ("Char" if dtype.itemsize == 1 else "Int"), dtype.itemsize


def _item(h5name, path, shape, dtype) -> str:
    nt, prec = _number_type(dtype)
    dims = " ".join(str(s) for s in shape)
    return (f'<DataItem Dimensions="{dims}" NumberType="{nt}" Precision="{prec}" '
            f'Format="HDF">{h5name}:{path}</DataItem>')


_HEAD = ('<?xml version="1.0" ?>\n<Xdmf Version="2.0">\n<Domain>\n'
         '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">\n')
_TAIL = "</Grid>\n</Domain>\n</Xdmf>\n"


def _grid(fr, dim: int) -> str:
    """One frame's grid: ``fr`` a dict with ``file``, ``path``, ``time``, ``n`` and
    ``fields`` = {name: (shape, dtype)}."""
    n = fr["n"]
    src, g = fr["file"], fr["path"].rstrip("/")
    lines = [f'<Grid Name={quoteattr(fr.get("name", g.rsplit("/", 1)[-1]))} '
             f'GridType="Uniform">',
             f'<Time Value="{fr["time"]!r}"/>',
             f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>',
             f'<Geometry GeometryType="{"XY" if dim == 2 else "XYZ"}">',
             _item(src, f"{g}/x", (n, dim), "f8"), "</Geometry>"]
    for name, (shape, dtype) in fr["fields"].items():
        if not shape or shape[0] != n:
            continue
        kind = "Scalar" if len(shape) == 1 else ("Vector" if shape[1] == dim else "Tensor")
        if len(shape) > 1 and kind == "Tensor" and shape[1] != dim * dim:
            continue
        lines += [f'<Attribute Name={quoteattr(_NAMES.get(name, name))} '
                  f'AttributeType="{kind}" Center="Node">',
                  _item(src, f"{g}/{name}", shape, dtype), "</Attribute>"]
    lines.append("</Grid>")
    return "\n".join(lines) + "\n"


def write_xdmf(path, frames, dim: int):
    """Write ``path`` describing ``frames`` (an iterable of :func:`_grid`'s dicts), under a
    temporary name renamed when complete."""
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        fh.write(_HEAD)
        for fr in frames:
            fh.write(_grid(fr, dim))
        fh.write(_TAIL)
    os.replace(tmp, path)


def append_xdmf(path, frame, dim: int):
    """Add one frame to the collection of ``path``, in place: its grid and the closing
    tags are written over the old closing tags in one write."""
    with open(path, "r+b") as fh:
        fh.seek(-len(_TAIL), os.SEEK_END)
        if fh.read() != _TAIL.encode():
            raise ValueError(f"{path} does not end as an mpsimplicit XDMF file")
        fh.seek(-len(_TAIL), os.SEEK_END)
        fh.write((_grid(frame, dim) + _TAIL).encode())
