"""heatpose: keypoint heatmaps -> 6D object poses, the C++ library's kernels from Python.

Points are (N, 3) numpy arrays (rows), poses are object -> camera (R 3x3, t 3), pixel
coordinates put pixel centres at integers. float32/float64 C-contiguous inputs are used in
place; other layouts and dtypes are converted once. See the README's Python section.
"""
from . import _heatpose as _ext
from ._heatpose import *  # noqa: F401,F403
from ._heatpose import __version__, _testing  # noqa: F401

__all__ = [name for name in dir(_ext) if not name.startswith("_")]
