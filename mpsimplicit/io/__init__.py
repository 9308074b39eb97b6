"""Output files: HDF5 frames and diagnostics, and the reader."""
from .hdf5 import Frame, HDF5Writer, Results, open_output, read

__all__ = ["HDF5Writer", "Results", "Frame", "read", "open_output"]
