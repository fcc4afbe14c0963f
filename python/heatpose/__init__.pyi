# Type stubs for the heatpose extension module (python/src/*.cpp).
# Every value class pickles (copy.copy / copy.deepcopy too): HeatmapCodec, CameraModel, Mesh, ObjectModel,
# CropTransform, DecodedKeypoints, PnpResult, PoseEstimate, GateReport.
# Heatmaps (the `heatmaps` of decode_heatmaps / estimate_pose): numpy arrays or CPU tensors (requires_grad is
# fine: read only, detached), float32 / float16 read in place, float64 converted to float32 once. A tensor on
# another device raises TypeError naming .cpu().
from typing import Any, Dict, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
ArrayLike = npt.ArrayLike
# (fx, fy, cx, cy), a 3x3 K, or a CameraModel. Every call that takes `camera` also takes, keyword-only,
# camera_matrix= (3x3) with dist_coeffs= (OpenCV's order, 4/5/8/12/14 values) or fisheye= (k1..k4).
Camera = Union[Sequence[float], npt.NDArray[np.float64], "CameraModel"]

class CameraModel:
    """K with OpenCV's distCoeffs, or cv::fisheye's k1..k4, or neither; pickleable."""
    def __init__(
        self, camera_matrix: ArrayLike, dist_coeffs: Optional[ArrayLike] = None, fisheye: Optional[ArrayLike] = None
    ) -> None: ...
    @property
    def camera_matrix(self) -> npt.NDArray[np.float64]: ...
    @property
    def dist_coeffs(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def fisheye(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def model(self) -> Literal["pinhole", "opencv", "fisheye"]: ...
    @property
    def intrinsics(self) -> Tuple[float, float, float, float]: ...
    def project(
        self, points: ArrayLike, R: Optional[ArrayLike] = None, t: Optional[ArrayLike] = None
    ) -> npt.NDArray[np.float64]: ...
    def undistort(self, points_2d: ArrayLike) -> npt.NDArray[np.float64]: ...
    def __eq__(self, other: object) -> bool: ...

DECODE_FAILURES: Tuple[str, ...]

class PoseError(RuntimeError): ...

class Mesh:
    """The array properties are read-only views of the mesh's storage (writing raises)."""
    def __init__(self, vertices: ArrayLike, faces: ArrayLike) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @vertices.setter
    def vertices(self, value: ArrayLike) -> None: ...  # (N, 3) with the same N, written in place
    @property
    def faces(self) -> npt.NDArray[np.int32]: ...
    @property
    def normals(self) -> npt.NDArray[np.float64]: ...
    @property
    def colors(self) -> npt.NDArray[np.float64]: ...
    @property
    def uvs(self) -> npt.NDArray[np.float64]: ...
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_faces(self) -> int: ...

def read_mesh(path: str, read_normals: bool = False, read_colors: bool = False, read_uvs: bool = False) -> Mesh: ...
def write_ply(path: str, mesh: Mesh, binary: bool = True) -> None: ...
def sample_surface(mesh: Mesh, count: int, seed: int = 0) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]: ...
def farthest_point_sampling(
    points: ArrayLike, k: int, start_index: int = -1, return_distances: bool = False
) -> Union[npt.NDArray[np.int64], Tuple[npt.NDArray[np.int64], npt.NDArray[np.floating]]]: ...
def point_curvature(points: ArrayLike, knn: int = 30) -> npt.NDArray[np.floating]: ...
def curvature_point_sampling(
    points: ArrayLike, k: int, mode: str = "weighted_fps", knn: int = 30, min_separation: float = 0.0
) -> npt.NDArray[np.int64]: ...
def point_diameter(points: ArrayLike) -> float: ...

class HeatmapCodec:
    def __init__(
        self,
        *,
        input_width: int = 256,
        input_height: int = 256,
        heatmap_width: int = 64,
        heatmap_height: int = 64,
        sigma: float = 2.0,
        alignment: str = "pixel_area",
        truncation: float = 3.0,
    ) -> None: ...
    input_width: int
    input_height: int
    heatmap_width: int
    heatmap_height: int
    sigma: float
    truncation: float
    alignment: str
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...
    def crop_to_heatmap(self, xy: ArrayLike) -> npt.NDArray[np.float64]: ...
    def heatmap_to_crop(self, xy: ArrayLike) -> npt.NDArray[np.float64]: ...

def focal_heatmap_loss(
    pred: ArrayLike, target: ArrayLike, alpha: float = 2.0, beta: float = 4.0, clamp: float = 1e-4
) -> float: ...
def render_heatmaps(
    codec: HeatmapCodec, keypoints: ArrayLike, out: Optional[npt.NDArray[np.float32]] = None, peak_on_pixel: bool = False
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float64]]: ...

class DecodedKeypoints:
    xy: npt.NDArray[np.float64]
    xy_hm: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]
    score: npt.NDArray[np.float64]
    valid: npt.NDArray[np.bool_]
    on_border: npt.NDArray[np.bool_]
    reason: npt.NDArray[np.int8]
    peak_hm: npt.NDArray[np.int32]
    plateau_pixels: npt.NDArray[np.int32]

def decode_heatmaps(
    codec: HeatmapCodec,
    heatmaps: Any,
    *,
    refinement: str = "dark",
    min_score: float = 0.0,
    negative_tolerance: float = 0.3,
    reject_border_peaks: bool = False,
    dark_sigma: float = 0.0,
    dark_truncation: float = 2.0,
    soft_argmax_radius: int = 0,
    min_variance: float = 1.0 / 12.0,
    threads: int = 1,
) -> DecodedKeypoints: ...

def epnp(
    points_3d: ArrayLike,
    points_2d: ArrayLike,
    camera: Optional[Camera] = None,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class CropTransform:
    def __init__(self, left: float, top: float, scale_x: float, scale_y: float, width: int, height: int) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...
    @staticmethod
    def from_box(
        box: ArrayLike, width: int = 256, height: int = 256, padding: float = 1.0, box_corner_origin: bool = False,
        keep_aspect: bool = True, box_format: str = "xywh"
    ) -> "CropTransform": ...
    left: float
    top: float
    scale_x: float
    scale_y: float
    width: int
    height: int
    def image_to_crop(self, xy: ArrayLike) -> npt.NDArray[np.float64]: ...
    def crop_to_image(self, xy: ArrayLike) -> npt.NDArray[np.float64]: ...
    def crop_camera(
        self,
        camera: Optional[Camera] = None,
        *,
        camera_matrix: Optional[ArrayLike] = None,
        dist_coeffs: Optional[ArrayLike] = None,
        fisheye: Optional[ArrayLike] = None,
    ) -> CameraModel: ...

class PnpResult:
    success: bool
    R: npt.NDArray[np.float64]
    t: npt.NDArray[np.float64]
    inliers: npt.NDArray[np.bool_]
    num_inliers: int
    iterations: int
    inlier_rms_px: float
    error: str
    def __bool__(self) -> bool: ...

def solve_pnp_ransac(
    points_3d: ArrayLike,
    points_2d: ArrayLike,
    camera: Optional[Camera] = None,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    threshold_px: float = 3.0,
    solver: str = "p3p",
    max_iterations: int = 10000,
    min_iterations: int = 10,
    confidence: float = 0.9999,
    seed: int = ...,
    local_optimization: bool = True,
    weights: Optional[ArrayLike] = None,
) -> PnpResult: ...

class PoseEstimate:
    success: bool
    R: npt.NDArray[np.float64]
    t: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]
    rotation_std_deg: npt.NDArray[np.float64]
    translation_std: npt.NDArray[np.float64]
    quality: float
    threshold_px: float
    inlier_rms_px: float
    num_used: int
    num_inliers: int
    iterations: int
    used: npt.NDArray[np.bool_]
    inliers: npt.NDArray[np.bool_]
    depth_inliers: npt.NDArray[np.bool_]
    keypoints_xy: npt.NDArray[np.float64]
    keypoint_scores: npt.NDArray[np.float64]
    keypoint_valid: npt.NDArray[np.bool_]
    rejection: str
    error: str
    timings_us: Dict[str, float]
    def __bool__(self) -> bool: ...

@overload
def estimate_pose(
    heatmaps: Any,
    box: Union[ArrayLike, CropTransform, Sequence[CropTransform]],
    camera: Camera,
    keypoints_3d: ArrayLike,
    *,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    codec: HeatmapCodec = ...,
    depth: Optional[ArrayLike] = None,
    depth_scale: float = 1.0,
    preset: str = "default",
    refinement: str = "preset",
    padding: float = 1.0,
    box_corner_origin: bool = False,
    box_format: str = "xywh",
    image_width: int = 0,
    image_height: int = 0,
    min_score: Optional[float] = None,
    negative_tolerance: Optional[float] = None,
    max_rotation_std_deg: float = 0.0,
    max_translation_std: float = 0.0,
    threads: int = 1,
) -> Union[PoseEstimate, list]: ...

@overload
def estimate_pose(
    heatmaps: Any,
    box: Union[ArrayLike, CropTransform, Sequence[CropTransform]],
    *,
    keypoints_3d: ArrayLike,
    camera_matrix: ArrayLike,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    codec: HeatmapCodec = ...,
    depth: Optional[ArrayLike] = None,
    depth_scale: float = 1.0,
    preset: str = "default",
    refinement: str = "preset",
    padding: float = 1.0,
    box_corner_origin: bool = False,
    box_format: str = "xywh",
    image_width: int = 0,
    image_height: int = 0,
    min_score: Optional[float] = None,
    negative_tolerance: Optional[float] = None,
    max_rotation_std_deg: float = 0.0,
    max_translation_std: float = 0.0,
    threads: int = 1,
) -> Union[PoseEstimate, list]: ...

@overload
def pose_from_keypoints(
    keypoints_xy: ArrayLike,
    camera: Camera,
    keypoints_3d: ArrayLike,
    *,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    information: Optional[ArrayLike] = None,
    covariances: Optional[ArrayLike] = None,
    scores: Optional[ArrayLike] = None,
    valid: Optional[ArrayLike] = None,
    threshold_px: float = 3.0,
    depth: Optional[ArrayLike] = None,
    depth_scale: float = 1.0,
    depth_sigma: float = 3.0,
    image_width: int = 0,
    image_height: int = 0,
    max_rotation_std_deg: float = 0.0,
    max_translation_std: float = 0.0,
) -> PoseEstimate: ...

@overload
def pose_from_keypoints(
    keypoints_xy: ArrayLike,
    *,
    keypoints_3d: ArrayLike,
    camera_matrix: ArrayLike,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    information: Optional[ArrayLike] = None,
    covariances: Optional[ArrayLike] = None,
    scores: Optional[ArrayLike] = None,
    valid: Optional[ArrayLike] = None,
    threshold_px: float = 3.0,
    depth: Optional[ArrayLike] = None,
    depth_scale: float = 1.0,
    depth_sigma: float = 3.0,
    image_width: int = 0,
    image_height: int = 0,
    max_rotation_std_deg: float = 0.0,
    max_translation_std: float = 0.0,
) -> PoseEstimate: ...

class GateReport:
    accepted: bool
    rejection: str
    quality: float
    inlier_fraction: float
    spread_ratio: float
    mirror_ratio: float
    scale_ratio: float
    image_scale: float
    def __bool__(self) -> bool: ...

def gate_pose(
    R: ArrayLike,
    t: ArrayLike,
    keypoints_3d: ArrayLike,
    inliers: ArrayLike,
    camera: Optional[Camera] = None,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    num_used: Optional[int] = None,
    keypoints_xy: Optional[ArrayLike] = None,
    information: Optional[ArrayLike] = None,
    covariance: Optional[ArrayLike] = None,
    image_width: int = 0,
    image_height: int = 0,
    max_rotation_std_deg: float = 0.0,
    max_translation_std: float = 0.0,
) -> GateReport: ...

def add_error(points: ArrayLike, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float: ...
def adds_error(points: ArrayLike, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float: ...
def mssd_error(
    points: ArrayLike, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike, symmetries: Optional[ArrayLike] = None
) -> float: ...
def mspd_error(
    points: ArrayLike,
    R_est: ArrayLike,
    t_est: ArrayLike,
    R_gt: ArrayLike,
    t_gt: ArrayLike,
    camera: Optional[Camera] = None,
    symmetries: Optional[ArrayLike] = None,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,  # any lens: projections go through it
    fisheye: Optional[ArrayLike] = None,
) -> float: ...
def rotation_error_deg(R_est: ArrayLike, R_gt: ArrayLike) -> float: ...

class ObjectModel:
    def __init__(
        self, points: ArrayLike, *, symmetric: bool = False, diameter: float = 0.0, symmetries: Optional[ArrayLike] = None
    ) -> None: ...
    @property
    def diameter(self) -> float: ...
    @property
    def symmetric(self) -> bool: ...
    @property
    def size(self) -> int: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...  # (N, 3), a read-only view
    @property
    def symmetries(self) -> npt.NDArray[np.float64]: ...  # (S, 4, 4), a read-only copy
    def threshold(self, fraction: float = 0.1) -> float: ...
    def add(self, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float: ...
    def adds(self, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float: ...
    def add_or_adds(self, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float: ...
    def mssd(self, R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float: ...
    def mspd(
        self,
        R_est: ArrayLike,
        t_est: ArrayLike,
        R_gt: ArrayLike,
        t_gt: ArrayLike,
        camera: Optional[Camera] = None,
        *,
        camera_matrix: Optional[ArrayLike] = None,
        dist_coeffs: Optional[ArrayLike] = None,
        fisheye: Optional[ArrayLike] = None,
    ) -> float: ...

def symmetry_transformations(
    discrete: Optional[ArrayLike] = None, continuous: Optional[Sequence[Tuple[ArrayLike, ArrayLike]]] = None,
    max_sym_disc_step: float = 0.01
) -> npt.NDArray[np.float64]: ...
def bop_select_estimates(targets: ArrayLike, estimates: Dict[str, ArrayLike]) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]: ...
def bop_recalls(
    targets: ArrayLike,
    ground_truths: Dict[Tuple[int, int], Sequence[Tuple[int, float]]],
    records: Sequence[Tuple[int, int, int, int, float, Dict[int, Union[float, Sequence[float]]]]],
    thresholds: Sequence[float],
    values_per_error: int = 1,
    visib_gt_min: float = -1.0,
) -> Dict[str, Any]: ...
def bop19_correct_thresholds() -> list: ...
def bop19_mspd_thresholds() -> list: ...

def read_bop_results_csv(path: str) -> Dict[str, npt.NDArray[Any]]: ...
def bop_mssd_thresholds(diameter: float) -> list: ...
def bop_mspd_thresholds(image_width: float) -> list: ...

from . import synth as synth
