"""Rendered training data: the generator heatpose's C++ evaluation uses too."""
from typing import Dict, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from . import CameraModel, Mesh

Camera = Union[Sequence[float], ArrayLike, CameraModel]

def demo_object() -> Mesh: ...
def cylinder(radius: float, height: float, segments: int = 32, stacks: int = 1) -> Mesh: ...
def make_training_batch(
    mesh: Mesh,
    keypoints_3d: ArrayLike,
    camera: Optional[Camera] = None,
    input_width: int = 128,
    input_height: int = 128,
    first_index: int = 0,
    count: int = 1,
    seed: int = 0,
    canonical_z_symmetry: bool = False,
    box_jitter: float = 0.1,
    z_min: float = 600.0,
    z_max: float = 1100.0,
    *,
    camera_matrix: Optional[ArrayLike] = None,  # with dist_coeffs= / fisheye=: crops of the raw, distorted image
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
) -> Dict[str, npt.NDArray[np.generic]]: ...
