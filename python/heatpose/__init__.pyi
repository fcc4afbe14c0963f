# Type stubs for the heatpose extension module (python/src/*.cpp).
# Every value class pickles (copy.copy / copy.deepcopy too): HeatmapCodec, CameraModel, Mesh, ObjectModel,
# CropTransform, DecodedKeypoints, PnpRansacResult, KeypointPoseResult, PipelineResult, GateReport, and the
# options classes (DecodeOptions, ..., PipelineOptions), whose constructors take their fields as keywords.
# Heatmaps (the `heatmaps` of decode_heatmaps / estimate_pose): numpy arrays or CPU tensors (requires_grad is
# fine: read only, detached), float32 / float16 read in place, float64 converted to float32 once. A tensor on
# another device raises TypeError naming .cpu().
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
ArrayLike = npt.ArrayLike
# (fx, fy, cx, cy), a 3x3 K, or a CameraModel. Every call that takes `camera` also takes, keyword-only,
# camera_matrix= (3x3) with dist_coeffs= (OpenCV's order, 4/5/8/12/14 values) or fisheye= (k1..k4).
Camera = Union[Sequence[float], npt.NDArray[Any], "CameraModel"]
# Heatmaps: a numpy array (float32 / float16 in place, float64 converted once), a CPU torch tensor, or anything
# with __dlpack__ / __array__.
Heatmaps = Any
BoxFormat = Literal["xywh", "xyxy", "cxcywh"]
Refinement = Literal["dark", "argmax", "quarter_offset", "soft_argmax", "gaussian_fit"]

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

class MeshReadOptions:
    """What read_mesh reads; keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    read_normals: bool
    read_colors: bool
    read_uvs: bool
    require_finite: bool
    def __init__(
        self, *, read_normals: bool = ..., read_colors: bool = ..., read_uvs: bool = ..., require_finite: bool = ...
    ) -> None: ...
    def replace(
        self, *, read_normals: bool = ..., read_colors: bool = ..., read_uvs: bool = ..., require_finite: bool = ...
    ) -> MeshReadOptions: ...
    def validate(self) -> None: ...
    @staticmethod
    def all() -> MeshReadOptions: ...

class CpsOptions:
    """Curvature point sampling; keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    mode: Literal["weighted_fps", "top_k", "separated"]
    knn: int
    min_separation: float
    def __init__(
        self, *, mode: Literal["weighted_fps", "top_k", "separated"] = ..., knn: int = ..., min_separation: float = ...
    ) -> None: ...
    def replace(
        self, *, mode: Literal["weighted_fps", "top_k", "separated"] = ..., knn: int = ..., min_separation: float = ...
    ) -> CpsOptions: ...
    def validate(self) -> None: ...

def read_mesh(
    path: str,
    options: Optional[MeshReadOptions] = None,
    *,
    read_normals: bool = ...,
    read_colors: bool = ...,
    read_uvs: bool = ...,
    require_finite: bool = ...,
) -> Mesh: ...
def write_ply(path: str, mesh: Mesh, binary: bool = True) -> None: ...
class SurfaceSampleOptions:
    """Area-uniform surface sampling; keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    seed: int
    def __init__(self, *, seed: int = ...) -> None: ...
    def replace(self, *, seed: int = ...) -> SurfaceSampleOptions: ...
    def validate(self) -> None: ...

class FpsOptions:
    """Farthest point sampling (start_index -1: PVNet's bounding-box-centre seed); keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    start_index: int
    def __init__(self, *, start_index: int = ...) -> None: ...
    def replace(self, *, start_index: int = ...) -> FpsOptions: ...
    def validate(self) -> None: ...

def sample_surface(
    mesh: Mesh, count: int, options: Optional[SurfaceSampleOptions] = None, *, seed: int = ...
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]: ...
@overload
def farthest_point_sampling(
    points: ArrayLike,
    k: int,
    options: Optional[FpsOptions] = None,
    *,
    return_distances: Literal[False] = False,
    start_index: int = ...,
) -> npt.NDArray[np.int64]: ...
@overload
def farthest_point_sampling(
    points: ArrayLike,
    k: int,
    options: Optional[FpsOptions] = None,
    *,
    return_distances: Literal[True],
    start_index: int = ...,
) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.floating[Any]]]: ...
def point_curvature(points: ArrayLike, knn: int = 30) -> npt.NDArray[np.floating[Any]]: ...
def curvature_point_sampling(
    points: ArrayLike,
    k: int,
    options: Optional[CpsOptions] = None,
    *,
    mode: Literal["weighted_fps", "top_k", "separated"] = ...,
    knn: int = ...,
    min_separation: float = ...,
) -> npt.NDArray[np.int64]: ...
def point_diameter(points: ArrayLike) -> float: ...

class HeatmapCodec:
    """A network's heatmap convention (C++ HeatmapCodec): the grid, how targets are drawn (target) and how maps are read (decoding). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    input_width: int
    input_height: int
    heatmap_width: int
    heatmap_height: int
    sigma: float
    alignment: Literal["pixel_area", "corner"]
    truncation: float
    target: HeatmapTargetOptions
    decoding: DecodeOptions
    def __init__(
        self,
        *,
        input_width: int = ...,
        input_height: int = ...,
        heatmap_width: int = ...,
        heatmap_height: int = ...,
        sigma: float = ...,
        alignment: Literal["pixel_area", "corner"] = ...,
        truncation: float = ...,
        target: HeatmapTargetOptions = ...,
        decoding: DecodeOptions = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        input_width: int = ...,
        input_height: int = ...,
        heatmap_width: int = ...,
        heatmap_height: int = ...,
        sigma: float = ...,
        alignment: Literal["pixel_area", "corner"] = ...,
        truncation: float = ...,
        target: HeatmapTargetOptions = ...,
        decoding: DecodeOptions = ...,
    ) -> HeatmapCodec: ...
    def validate(self) -> None: ...
    def crop_to_heatmap(self, xy: ArrayLike) -> npt.NDArray[np.float64]: ...
    def heatmap_to_crop(self, xy: ArrayLike) -> npt.NDArray[np.float64]: ...

Loss = Literal["trivial", "huber", "cauchy", "truncated"]

class DecodeOptions:
    """How decode_heatmaps reads maps (C++ DecodeOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    refinement: Refinement
    min_score: float
    negative_tolerance: float
    reject_border_peaks: bool
    dark_sigma: float
    dark_truncation: float
    soft_argmax_radius: int
    min_variance: float
    def __init__(
        self,
        *,
        refinement: Refinement = ...,
        min_score: float = ...,
        negative_tolerance: float = ...,
        reject_border_peaks: bool = ...,
        dark_sigma: float = ...,
        dark_truncation: float = ...,
        soft_argmax_radius: int = ...,
        min_variance: float = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        refinement: Refinement = ...,
        min_score: float = ...,
        negative_tolerance: float = ...,
        reject_border_peaks: bool = ...,
        dark_sigma: float = ...,
        dark_truncation: float = ...,
        soft_argmax_radius: int = ...,
        min_variance: float = ...,
    ) -> DecodeOptions: ...
    def validate(self) -> None: ...

class HeatmapTargetOptions:
    """How render_heatmaps draws targets. Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    peak_on_pixel: bool
    def __init__(self, *, peak_on_pixel: bool = ...) -> None: ...
    def replace(self, *, peak_on_pixel: bool = ...) -> HeatmapTargetOptions: ...
    def validate(self) -> None: ...

class RansacOptions:
    """The RANSAC engine's options, shared by every estimator (C++ RansacOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    confidence: float
    min_iterations: int
    max_iterations: int
    seed: int
    sampling: Literal["auto", "uniform", "prosac"]
    local_optimization: bool
    local_optimization_steps: int
    final_refinement: bool
    final_steps: int
    final_threshold_scale: float
    min_inliers: int
    prosac_uniform_after: int
    def __init__(
        self,
        *,
        confidence: float = ...,
        min_iterations: int = ...,
        max_iterations: int = ...,
        seed: int = ...,
        sampling: Literal["auto", "uniform", "prosac"] = ...,
        local_optimization: bool = ...,
        local_optimization_steps: int = ...,
        final_refinement: bool = ...,
        final_steps: int = ...,
        final_threshold_scale: float = ...,
        min_inliers: int = ...,
        prosac_uniform_after: int = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        confidence: float = ...,
        min_iterations: int = ...,
        max_iterations: int = ...,
        seed: int = ...,
        sampling: Literal["auto", "uniform", "prosac"] = ...,
        local_optimization: bool = ...,
        local_optimization_steps: int = ...,
        final_refinement: bool = ...,
        final_steps: int = ...,
        final_threshold_scale: float = ...,
        min_inliers: int = ...,
        prosac_uniform_after: int = ...,
    ) -> RansacOptions: ...
    def validate(self) -> None: ...

class RefineOptions:
    """Levenberg-Marquardt pose refinement (C++ RefineOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    max_iterations: int
    loss: Loss
    loss_scale: float
    depth_loss: Loss
    depth_loss_scale: float
    step_tolerance: float
    cost_tolerance: float
    def __init__(
        self,
        *,
        max_iterations: int = ...,
        loss: Loss = ...,
        loss_scale: float = ...,
        depth_loss: Loss = ...,
        depth_loss_scale: float = ...,
        step_tolerance: float = ...,
        cost_tolerance: float = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        max_iterations: int = ...,
        loss: Loss = ...,
        loss_scale: float = ...,
        depth_loss: Loss = ...,
        depth_loss_scale: float = ...,
        step_tolerance: float = ...,
        cost_tolerance: float = ...,
    ) -> RefineOptions: ...
    def validate(self) -> None: ...

class PnpRansacOptions:
    """Robust PnP: the engine, the final refinement, the minimal solver and the inlier threshold Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    ransac: RansacOptions
    refine: RefineOptions
    solver: Literal["p3p", "epnp"]
    epnp_sample_size: int
    threshold_px: float
    local_optimization_iterations: int
    def __init__(
        self,
        *,
        ransac: RansacOptions = ...,
        refine: RefineOptions = ...,
        solver: Literal["p3p", "epnp"] = ...,
        epnp_sample_size: int = ...,
        threshold_px: float = ...,
        local_optimization_iterations: int = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        ransac: RansacOptions = ...,
        refine: RefineOptions = ...,
        solver: Literal["p3p", "epnp"] = ...,
        epnp_sample_size: int = ...,
        threshold_px: float = ...,
        local_optimization_iterations: int = ...,
    ) -> PnpRansacOptions: ...
    def validate(self) -> None: ...

class RigidRansacOptions:
    """Robust 3D-3D alignment (C++ RigidRansacOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    ransac: RansacOptions
    threshold: float
    def __init__(self, *, ransac: RansacOptions = ..., threshold: float = ...) -> None: ...
    def replace(self, *, ransac: RansacOptions = ..., threshold: float = ...) -> RigidRansacOptions: ...
    def validate(self) -> None: ...

class PoseGateOptions:
    """The pose-validity gate every success passes (C++ PoseGateOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    min_inliers: int
    min_inlier_fraction: float
    min_spread_fraction: float
    view_margin: float
    image_width: int
    image_height: int
    max_rotation_std_deg: float
    max_relative_depth_std: float
    max_translation_std: float
    check_mirror: bool
    check_scale: bool
    competitor_f: float
    max_scale_error: float
    def __init__(
        self,
        *,
        min_inliers: int = ...,
        min_inlier_fraction: float = ...,
        min_spread_fraction: float = ...,
        view_margin: float = ...,
        image_width: int = ...,
        image_height: int = ...,
        max_rotation_std_deg: float = ...,
        max_relative_depth_std: float = ...,
        max_translation_std: float = ...,
        check_mirror: bool = ...,
        check_scale: bool = ...,
        competitor_f: float = ...,
        max_scale_error: float = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        min_inliers: int = ...,
        min_inlier_fraction: float = ...,
        min_spread_fraction: float = ...,
        view_margin: float = ...,
        image_width: int = ...,
        image_height: int = ...,
        max_rotation_std_deg: float = ...,
        max_relative_depth_std: float = ...,
        max_translation_std: float = ...,
        check_mirror: bool = ...,
        check_scale: bool = ...,
        competitor_f: float = ...,
        max_scale_error: float = ...,
    ) -> PoseGateOptions: ...
    def validate(self) -> None: ...

class KeypointPoseOptions:
    """Keypoints -> pose: selection, RANSAC PnP, refinement, gate (C++ KeypointPoseOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    drop_duplicate_pixels: bool
    use_scores: bool
    use_covariance: bool
    min_keypoints: int
    pnp: PnpRansacOptions
    gate: PoseGateOptions
    def __init__(
        self,
        *,
        drop_duplicate_pixels: bool = ...,
        use_scores: bool = ...,
        use_covariance: bool = ...,
        min_keypoints: int = ...,
        pnp: PnpRansacOptions = ...,
        gate: PoseGateOptions = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        drop_duplicate_pixels: bool = ...,
        use_scores: bool = ...,
        use_covariance: bool = ...,
        min_keypoints: int = ...,
        pnp: PnpRansacOptions = ...,
        gate: PoseGateOptions = ...,
    ) -> KeypointPoseOptions: ...
    def validate(self) -> None: ...

class DepthOptions:
    """The RGB-D stage (C++ DepthOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    depth_scale: float
    depth_window: int
    depth_sigma: float
    rigid: RigidRansacOptions
    joint_refine: RefineOptions
    def __init__(
        self,
        *,
        depth_scale: float = ...,
        depth_window: int = ...,
        depth_sigma: float = ...,
        rigid: RigidRansacOptions = ...,
        joint_refine: RefineOptions = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        depth_scale: float = ...,
        depth_window: int = ...,
        depth_sigma: float = ...,
        rigid: RigidRansacOptions = ...,
        joint_refine: RefineOptions = ...,
    ) -> DepthOptions: ...
    def validate(self) -> None: ...

class PipelineOptions:
    """Heatmaps -> pose (C++ PipelineOptions): codec (HeatmapCodec: the grid and the decoding), Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    codec: HeatmapCodec
    min_keypoint_score: float
    border_variance_scale: float
    threshold_heatmap_px: float
    pose: KeypointPoseOptions
    def __init__(
        self,
        *,
        codec: HeatmapCodec = ...,
        min_keypoint_score: float = ...,
        border_variance_scale: float = ...,
        threshold_heatmap_px: float = ...,
        pose: KeypointPoseOptions = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        codec: HeatmapCodec = ...,
        min_keypoint_score: float = ...,
        border_variance_scale: float = ...,
        threshold_heatmap_px: float = ...,
        pose: KeypointPoseOptions = ...,
    ) -> PipelineOptions: ...
    def validate(self) -> None: ...
    @staticmethod
    def paper(codec: Optional[HeatmapCodec] = None) -> PipelineOptions: ...

class CropOptions:
    """How a detection box becomes the network's crop (C++ CropOptions). Keyword construction checked by the C++ validate(); pickleable."""
    _fields: Tuple[str, ...]
    output_width: int
    output_height: int
    padding: float
    aspect: Literal["keep", "stretch"]
    origin: Literal["pixel_centre", "pixel_corner"]
    def __init__(
        self,
        *,
        output_width: int = ...,
        output_height: int = ...,
        padding: float = ...,
        aspect: Literal["keep", "stretch"] = ...,
        origin: Literal["pixel_centre", "pixel_corner"] = ...,
    ) -> None: ...
    def replace(
        self,
        *,
        output_width: int = ...,
        output_height: int = ...,
        padding: float = ...,
        aspect: Literal["keep", "stretch"] = ...,
        origin: Literal["pixel_centre", "pixel_corner"] = ...,
    ) -> CropOptions: ...
    def validate(self) -> None: ...

def focal_heatmap_loss(
    pred: ArrayLike, target: ArrayLike, alpha: float = 2.0, beta: float = 4.0, clamp: float = 1e-4
) -> float: ...
def render_heatmaps(
    codec: HeatmapCodec,
    keypoints: ArrayLike,
    out: Optional[npt.NDArray[np.float32]] = None,
    options: Optional[HeatmapTargetOptions] = None,
    *,
    peak_on_pixel: bool = ...,
) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float64]]: ...

class DecodedKeypoints:
    """decode_heatmaps' result: new arrays with the maps' leading shape (K,) or (N, K); pickleable."""
    xy: npt.NDArray[np.float64]
    xy_hm: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]
    score: npt.NDArray[np.float64]
    valid: npt.NDArray[np.bool_]
    on_border: npt.NDArray[np.bool_]
    reason: npt.NDArray[np.int8]
    peak_hm: npt.NDArray[np.int32]
    plateau_pixels: npt.NDArray[np.int32]

class DecoderMismatchWarning(UserWarning):
    """decode_heatmaps was asked for a refinement that is not the one matched to the codec's targets."""

def decoder_mismatch(codec: HeatmapCodec, refinement: Refinement) -> Optional[str]: ...

def decode_heatmaps(
    codec: HeatmapCodec,
    heatmaps: Heatmaps,
    options: Optional[DecodeOptions] = None,
    *,
    threads: int = 1,
    refinement: Refinement = ...,
    min_score: float = ...,
    negative_tolerance: float = ...,
    reject_border_peaks: bool = ...,
    dark_sigma: float = ...,
    dark_truncation: float = ...,
    soft_argmax_radius: int = ...,
    min_variance: float = ...,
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
    """image px <-> crop px of one detection; a value (==, hash), pickleable."""
    def __init__(self, left: float, top: float, scale_x: float, scale_y: float, width: int, height: int) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...
    @staticmethod
    def from_box(
        box: ArrayLike,
        options: Optional[CropOptions] = None,
        *,
        box_format: BoxFormat = "xywh",
        output_width: int = ...,
        output_height: int = ...,
        padding: float = ...,
        aspect: Literal["keep", "stretch"] = ...,
        origin: Literal["pixel_centre", "pixel_corner"] = ...,
    ) -> CropTransform: ...
    @property
    def left(self) -> float: ...
    @property
    def top(self) -> float: ...
    @property
    def scale_x(self) -> float: ...
    @property
    def scale_y(self) -> float: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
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

class PnpRansacResult:
    """solve_pnp_ransac's result; arrays are read-only views; pickleable."""
    @property
    def success(self) -> bool: ...
    @property
    def R(self) -> npt.NDArray[np.float64]: ...
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def inliers(self) -> npt.NDArray[np.bool_]: ...
    @property
    def num_inliers(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def local_optimizations(self) -> int: ...
    @property
    def inlier_rms_px(self) -> float: ...
    @property
    def error(self) -> str: ...
    @property
    def error_code(self) -> str: ...
    def __bool__(self) -> bool: ...

def solve_pnp_ransac(
    points_3d: ArrayLike,
    points_2d: ArrayLike,
    camera: Optional[Camera] = None,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    options: Optional[PnpRansacOptions] = None,
    weights: Optional[ArrayLike] = None,
    ransac: RansacOptions = ...,
    refine: RefineOptions = ...,
    solver: Literal["p3p", "epnp"] = ...,
    epnp_sample_size: int = ...,
    threshold_px: float = ...,
    local_optimization_iterations: int = ...,
) -> PnpRansacResult: ...

class PipelineTimings:
    @property
    def decode_us(self) -> float: ...
    @property
    def ransac_us(self) -> float: ...
    @property
    def depth_us(self) -> float: ...
    @property
    def total_us(self) -> float: ...

class KeypointPoseResult:
    """pose_from_keypoints' result (and estimate_pose's base); arrays are read-only views; pickleable."""
    @property
    def success(self) -> bool: ...
    @property
    def R(self) -> npt.NDArray[np.float64]: ...
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def covariance(self) -> npt.NDArray[np.float64]: ...
    @property
    def rotation_std_deg(self) -> npt.NDArray[np.float64]: ...
    @property
    def translation_std(self) -> npt.NDArray[np.float64]: ...
    @property
    def used(self) -> npt.NDArray[np.bool_]: ...
    @property
    def inliers(self) -> npt.NDArray[np.bool_]: ...
    @property
    def depth_inliers(self) -> npt.NDArray[np.bool_]: ...
    @property
    def num_used(self) -> int: ...
    @property
    def num_inliers(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def inlier_rms_px(self) -> float: ...
    @property
    def threshold_px(self) -> float: ...
    @property
    def quality(self) -> float: ...
    @property
    def rejection(self) -> str: ...
    @property
    def timings(self) -> PipelineTimings: ...
    @property
    def error(self) -> str: ...
    @property
    def error_code(self) -> str: ...
    def __bool__(self) -> bool: ...

class PipelineResult(KeypointPoseResult):
    """estimate_pose's result: a KeypointPoseResult and the K decoded keypoints (image px)."""
    @property
    def keypoints(self) -> DecodedKeypoints: ...

# estimate_pose: one detection ((K, H, W) maps, one box or CropTransform) gives a PipelineResult, a batch
# ((N, K, H, W) maps, N boxes or crops) a list of them. An ndarray box can be either (shape (4,) or (N, 4)).
@overload
def estimate_pose(
    heatmaps: Heatmaps,
    box: Union[CropTransform, Tuple[float, float, float, float], Sequence[float]],
    camera: Optional[Camera] = None,
    keypoints_3d: ArrayLike = ...,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    codec: Optional[HeatmapCodec] = None,
    options: Optional[PipelineOptions] = None,
    crop: Optional[CropOptions] = None,
    box_format: BoxFormat = "xywh",
    depth: Optional[ArrayLike] = None,
    depth_options: Optional[DepthOptions] = None,
    threads: int = 1,
) -> PipelineResult: ...
@overload
def estimate_pose(
    heatmaps: Heatmaps,
    box: Union[Sequence[CropTransform], Sequence[Sequence[float]]],
    camera: Optional[Camera] = None,
    keypoints_3d: ArrayLike = ...,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    codec: Optional[HeatmapCodec] = None,
    options: Optional[PipelineOptions] = None,
    crop: Optional[CropOptions] = None,
    box_format: BoxFormat = "xywh",
    depth: Optional[ArrayLike] = None,
    depth_options: Optional[DepthOptions] = None,
    threads: int = 1,
) -> List[PipelineResult]: ...
@overload
def estimate_pose(
    heatmaps: Heatmaps,
    box: npt.NDArray[Any],
    camera: Optional[Camera] = None,
    keypoints_3d: ArrayLike = ...,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    codec: Optional[HeatmapCodec] = None,
    options: Optional[PipelineOptions] = None,
    crop: Optional[CropOptions] = None,
    box_format: BoxFormat = "xywh",
    depth: Optional[ArrayLike] = None,
    depth_options: Optional[DepthOptions] = None,
    threads: int = 1,
) -> Any: ...  # PipelineResult for a (4,) box, List[PipelineResult] for (N, 4) boxes

def pose_from_keypoints(
    keypoints_xy: ArrayLike,
    camera: Optional[Camera] = None,
    keypoints_3d: ArrayLike = ...,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    information: Optional[ArrayLike] = None,
    covariances: Optional[ArrayLike] = None,
    scores: Optional[ArrayLike] = None,
    valid: Optional[ArrayLike] = None,
    options: Optional[KeypointPoseOptions] = None,
    depth: Optional[ArrayLike] = None,
    depth_options: Optional[DepthOptions] = None,
) -> KeypointPoseResult: ...

class GateReport:
    @property
    def accepted(self) -> bool: ...
    @property
    def rejection(self) -> str: ...
    @property
    def quality(self) -> float: ...
    @property
    def inlier_fraction(self) -> float: ...
    @property
    def spread_ratio(self) -> float: ...
    @property
    def mirror_ratio(self) -> float: ...
    @property
    def scale_ratio(self) -> float: ...
    @property
    def image_scale(self) -> float: ...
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
    options: Optional[PoseGateOptions] = None,
    min_inliers: int = ...,
    min_inlier_fraction: float = ...,
    min_spread_fraction: float = ...,
    view_margin: float = ...,
    image_width: int = ...,
    image_height: int = ...,
    max_rotation_std_deg: float = ...,
    max_relative_depth_std: float = ...,
    max_translation_std: float = ...,
    check_mirror: bool = ...,
    check_scale: bool = ...,
    competitor_f: float = ...,
    max_scale_error: float = ...,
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
        self,
        points: ArrayLike,
        *,
        symmetric: bool = False,
        diameter: float = 0.0,
        symmetries: Optional[ArrayLike] = None,
        leaf_size: int = 32,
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
def bop19_correct_thresholds() -> List[float]: ...
def bop19_mspd_thresholds() -> List[float]: ...

def read_bop_results_csv(path: str) -> Dict[str, npt.NDArray[Any]]: ...
def bop_mssd_thresholds(diameter: float) -> List[float]: ...
def bop_mspd_thresholds(image_width: float) -> List[float]: ...

from . import synth as synth

# ---- BOP scoring: VSD, the model depth it is computed on, and the BOP19 evaluation's kernels
# (python/src/bind_metrics.cpp; used by heatpose.bop, the Python heatpose-bop).
class VsdOptions:
    """BOP19's VSD; keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    delta: float
    taus: Tuple[float, ...]
    normalized_by_diameter: bool
    def __init__(self, *, delta: float = ..., taus: Sequence[float] = ..., normalized_by_diameter: bool = ...) -> None: ...
    def replace(self, *, delta: float = ..., taus: Sequence[float] = ..., normalized_by_diameter: bool = ...) -> VsdOptions: ...
    def validate(self) -> None: ...

def vsd_error(
    depth_test: ArrayLike,
    depth_est: ArrayLike,
    depth_gt: ArrayLike,
    camera: Optional[Camera],
    diameter: float,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
    options: Optional[VsdOptions] = None,
    delta: float = ...,
    taus: Sequence[float] = ...,
    normalized_by_diameter: bool = ...,
) -> list[float]: ...  # one error in [0, 1] per tau (default BOP19's 10)
def render_depth(
    mesh: Mesh,
    R: ArrayLike,
    t: ArrayLike,
    camera: Optional[Camera],
    width: int,
    height: int,
    *,
    camera_matrix: Optional[ArrayLike] = None,
    dist_coeffs: Optional[ArrayLike] = None,
    fisheye: Optional[ArrayLike] = None,
) -> npt.NDArray[np.float32]: ...  # (height, width) camera-frame z, 0 = background
def overlapping_sphere_projections(radius: float, t_est: ArrayLike, t_gt: ArrayLike) -> bool: ...
def bop_test_image_width(dataset: str) -> int: ...  # 0 for an unknown name
def bop_symmetric_object_ids(dataset: str) -> list[int]: ...
def bop_assign(
    targets: ArrayLike,
    ground_truths: Dict[Tuple[int, int], Sequence[Tuple[int, float]]],
    records: Sequence[Tuple[int, int, int, int, float, Dict[int, Union[float, Sequence[float]]]]],
    threshold: float = ...,  # +inf
    value: int = 0,
    values_per_error: int = 1,
    visib_gt_min: float = -1.0,
) -> npt.NDArray[np.int64]: ...  # per record its gt_id, or -1
def projection_error_2d(
    points: ArrayLike,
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
class CmDegreeOptions:
    """n cm n degree; keyword construction; pickleable."""
    _fields: Tuple[str, ...]
    max_translation: float
    max_rotation_deg: float
    def __init__(self, *, max_translation: float = ..., max_rotation_deg: float = ...) -> None: ...
    def replace(self, *, max_translation: float = ..., max_rotation_deg: float = ...) -> CmDegreeOptions: ...
    def validate(self) -> None: ...

def cm_degree_correct(
    R_est: ArrayLike,
    t_est: ArrayLike,
    R_gt: ArrayLike,
    t_gt: ArrayLike,
    options: Optional[CmDegreeOptions] = None,
    *,
    max_translation: float = ...,
    max_rotation_deg: float = ...,
) -> bool: ...
def accuracy(errors: Sequence[float], threshold: float) -> float: ...
def vocap_auc(errors: Sequence[float], max_threshold: float) -> float: ...
def recall_curve(errors: Sequence[float], thresholds: Sequence[float]) -> list[float]: ...
def linear_thresholds(first: float, last: float, count: int) -> list[float]: ...
