"""Rendered training data: the generator heatpose's C++ evaluation uses too."""
from typing import Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from . import CameraModel, Mesh

Camera = Union[Sequence[float], ArrayLike, CameraModel]

class TrainingSampleOptions:
    """How make_training_batch draws a sample; keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    z_min: float
    z_max: float
    lateral: float
    box_jitter: float
    crop_padding: float
    image_width: int
    image_height: int
    ambient_min: float
    ambient_max: float
    background_noise: float
    canonical_z_symmetry: bool
    max_attempts: int
    def __init__(
        self,
        *,
        z_min: float = ...,
        z_max: float = ...,
        lateral: float = ...,
        box_jitter: float = ...,
        crop_padding: float = ...,
        image_width: int = ...,
        image_height: int = ...,
        ambient_min: float = ...,
        ambient_max: float = ...,
        background_noise: float = ...,
        canonical_z_symmetry: bool = ...,
        max_attempts: int = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        z_min: float = ...,
        z_max: float = ...,
        lateral: float = ...,
        box_jitter: float = ...,
        crop_padding: float = ...,
        image_width: int = ...,
        image_height: int = ...,
        ambient_min: float = ...,
        ambient_max: float = ...,
        background_noise: float = ...,
        canonical_z_symmetry: bool = ...,
        max_attempts: int = ...,
    ) -> TrainingSampleOptions: ...
    def validate(self) -> None: ...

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
    *,
    camera_matrix: Optional[ArrayLike] = None,  # with dist_coeffs= / fisheye=: crops of the raw, distorted image
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    options: Optional[TrainingSampleOptions] = None,
    z_min: float = ...,
    z_max: float = ...,
    lateral: float = ...,
    box_jitter: float = ...,
    crop_padding: float = ...,
    image_width: int = ...,
    image_height: int = ...,
    ambient_min: float = ...,
    ambient_max: float = ...,
    background_noise: float = ...,
    canonical_z_symmetry: bool = ...,
    max_attempts: int = ...,
) -> Dict[str, npt.NDArray[np.generic]]: ...
