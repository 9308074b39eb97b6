"""Output files: HDF5 frames and diagnostics, and the reader."""
from .hdf5 import Frame, Results, open_output, read
from .writer import HDF5Writer

__all__ = ["HDF5Writer", "Results", "Frame", "read", "open_output"]
