"""XDMF (version 2) description of an output file, so ParaView and VisIt open the time series.

One temporal collection of point clouds (``Polyvertex`` topology), one grid per frame,
pointing into the HDF5 file beside it: geometry from ``x`` (``XY`` in 2D, ``XYZ`` in 3D),
point attributes ``velocity`` (vector), ``pressure``, ``kind``, ``id`` and every model field
of the frame. The file is rewritten (atomically) after every frame, so it always matches the
complete frames of the HDF5 file.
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


def write_xdmf(path, h5name: str, frames: list, dim: int):
    """Write ``path`` describing ``frames`` (dicts with ``path``, ``time``, ``n`` and
    ``fields`` = {name: (shape, dtype)}) of the HDF5 file ``h5name`` (relative name)."""
    lines = ['<?xml version="1.0" ?>', '<Xdmf Version="2.0">', "<Domain>",
             '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">']
    geometry = "XY" if dim == 2 else "XYZ"
    for fr in frames:
        n = fr["n"]
        src, g = fr.get("file", h5name), fr["path"].rstrip("/")
        lines += [f'<Grid Name={quoteattr(fr.get("name", g.rsplit("/", 1)[-1]))} '
                  f'GridType="Uniform">',
                  f'<Time Value="{fr["time"]!r}"/>',
                  f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>',
                  f'<Geometry GeometryType="{geometry}">',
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
    lines += ["</Grid>", "</Domain>", "</Xdmf>"]
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    os.replace(tmp, path)
