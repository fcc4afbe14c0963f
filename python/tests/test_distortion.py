"""Lens distortion from Python (issue 28): cameras as OpenCV users pass them.

Every call that takes `camera` also takes camera_matrix= with dist_coeffs= (OpenCV's order) or
fisheye= (cv::fisheye), and a heatpose.CameraModel. The oracle is a numpy transcription of
OpenCV's projection (modules/calib3d/src/calibration.cpp cvProjectPoints2Internal, fisheye.cpp
projectPoints); where cv2 is installed (Debian python3-opencv) heatpose is compared with it too.
"""
import multiprocessing
import operator
import pickle

import numpy as np
import pytest

import heatpose as hp

K = np.array([[600.0, 0.0, 320.0], [0.0, 610.0, 240.0], [0.0, 0.0, 1.0]])
W, H = 640, 480
# Lenses that stay one-to-one out to the image corners (r ~ 0.67 normalised).
LENSES = {
    "opencv5": dict(dist_coeffs=np.array([-0.28, 0.09, 0.0012, -0.0008, -0.012])),
    "opencv8": dict(dist_coeffs=np.array([0.35, -0.05, 0.001, 0.0005, 0.002, 0.62, -0.02, 0.01])),
    "opencv12": dict(dist_coeffs=np.array([-0.25, 0.07, 0.001, -0.001, -0.01, 0.0, 0.0, 0.0, 0.002, -0.001, 0.0015, 0.0005])),
    "opencv14": dict(dist_coeffs=np.array([-0.25, 0.07, 0.001, -0.001, -0.01, 0.05, 0.01, 0.0, 0.002, -0.001, 0.0015, 0.0005, 0.01, -0.008])),
    "fisheye": dict(fisheye=np.array([0.05, -0.01, 0.004, -0.001])),
}


def rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


# --- the oracle: OpenCV's formulas in numpy ---------------------------------------------------

def tilt_matrix(taux, tauy):
    """OpenCV's computeTiltProjectionMatrix."""
    cx, sx, cy, sy = np.cos(taux), np.sin(taux), np.cos(tauy), np.sin(tauy)
    rot_x = np.array([[1, 0, 0], [0, cx, sx], [0, -sx, cx]])
    rot_y = np.array([[cy, 0, -sy], [0, 1, 0], [sy, 0, cy]])
    rot_xy = rot_y @ rot_x
    proj_z = np.array([[rot_xy[2, 2], 0, -rot_xy[0, 2]], [0, rot_xy[2, 2], -rot_xy[1, 2]], [0, 0, 1]])
    return proj_z @ rot_xy


def oracle_project(points_cam, camera_matrix, dist_coeffs=None, fisheye=None):
    x, y = points_cam[:, 0] / points_cam[:, 2], points_cam[:, 1] / points_cam[:, 2]
    fx, fy, cx, cy = camera_matrix[0, 0], camera_matrix[1, 1], camera_matrix[0, 2], camera_matrix[1, 2]
    if fisheye is not None:
        k1, k2, k3, k4 = fisheye
        r = np.hypot(x, y)
        theta = np.arctan(r)
        t2 = theta * theta
        theta_d = theta * (1 + k1 * t2 + k2 * t2**2 + k3 * t2**3 + k4 * t2**4)
        scale = np.where(r > 1e-8, theta_d / np.where(r > 1e-8, r, 1), 1.0)
        return np.c_[fx * x * scale + cx, fy * y * scale + cy]
    k = np.zeros(14)
    if dist_coeffs is not None:
        d = np.ravel(dist_coeffs)
        k[: d.size] = d
    r2 = x * x + y * y
    r4, r6 = r2 * r2, r2 * r2 * r2
    a1, a2, a3 = 2 * x * y, r2 + 2 * x * x, r2 + 2 * y * y
    cdist = 1 + k[0] * r2 + k[1] * r4 + k[4] * r6
    icdist2 = 1.0 / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6)
    xd = x * cdist * icdist2 + k[2] * a1 + k[3] * a2 + k[8] * r2 + k[9] * r4
    yd = y * cdist * icdist2 + k[2] * a3 + k[3] * a1 + k[10] * r2 + k[11] * r4
    v = tilt_matrix(k[12], k[13]) @ np.vstack([xd, yd, np.ones_like(xd)])
    inv = np.where(v[2] != 0, 1.0 / v[2], 1.0)
    return np.c_[fx * v[0] * inv + cx, fy * v[1] * inv + cy]


def camera_points(rng, n, z=(1.5, 4.0), reach=0.62):
    """Camera-frame points whose rays fill the image out to its corners."""
    xy = rng.uniform(-reach, reach, (n, 2)) * [1.0, 0.75]
    zz = rng.uniform(*z, n)
    return np.c_[xy * zz[:, None], zz]


def corner_scene(lens, n=40, seed=1):
    """A true pose and an object whose distorted projections cover the image, corners included."""
    camera = hp.CameraModel(K, **lens)
    corners = np.array([[0, 0], [W - 1, 0], [0, H - 1], [W - 1, H - 1]], float)
    rng = np.random.default_rng(seed)
    pixels = np.r_[corners, rng.uniform([0, 0], [W - 1, H - 1], (n - 4, 2))]
    rays = camera.undistort(pixels)
    depth = rng.uniform(600, 900, n)
    p_cam = np.c_[rays * depth[:, None], depth]
    R = rotation([0.3, -0.5, 0.8], 0.7)
    t = np.array([15.0, -20.0, 750.0])
    points = (p_cam - t) @ R  # object frame: R^T (p - t)
    uv = oracle_project(points @ R.T + t, K, lens.get("dist_coeffs"), lens.get("fisheye"))
    assert np.abs(uv - pixels).max() < 1e-7  # heatpose's undistort inverts OpenCV's model
    return camera, points, uv, R, t


def pose_error(R, t, R_gt, t_gt):
    rot = np.degrees(np.arccos(np.clip((np.trace(R @ R_gt.T) - 1) / 2, -1, 1)))
    return rot, np.linalg.norm(t - t_gt) / np.linalg.norm(t_gt)


# --- projection and undistortion ---------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(LENSES))
def test_project_matches_opencvs_formula(name):
    lens = LENSES[name]
    camera = hp.CameraModel(K, **lens)
    p = camera_points(np.random.default_rng(0), 200)
    expected = oracle_project(p, K, lens.get("dist_coeffs"), lens.get("fisheye"))
    assert np.abs(camera.project(p) - expected).max() < 1e-9
    # The object-frame form with R, t.
    R, t = rotation([1, 2, 3], 0.4), np.array([0.1, -0.2, 0.3])
    obj = (p - t) @ R
    assert np.abs(camera.project(obj, R=R, t=t) - expected).max() < 1e-9
    # undistort: normalised rays (x/z, y/z) back.
    assert np.abs(camera.undistort(expected) - p[:, :2] / p[:, 2:]).max() < 1e-9


def test_camera_model_properties():
    c = hp.CameraModel(K, dist_coeffs=LENSES["opencv5"]["dist_coeffs"].reshape(1, 5))
    assert c.model == "opencv" and c.dist_coeffs.shape == (5,) and c.fisheye is None
    np.testing.assert_array_equal(c.camera_matrix, K)
    assert c.intrinsics == (600.0, 610.0, 320.0, 240.0)
    f = hp.CameraModel(K, fisheye=LENSES["fisheye"]["fisheye"].reshape(4, 1))
    assert f.model == "fisheye" and f.dist_coeffs is None and f.fisheye.shape == (4,)
    p = hp.CameraModel(K)
    assert p.model == "pinhole" and p.dist_coeffs is None and p.fisheye is None
    assert hp.CameraModel(K, dist_coeffs=np.zeros((0,))).model == "pinhole"  # cv2: empty = no distortion
    assert "dist_coeffs=[" in repr(c) and "fisheye=[" in repr(f)
    assert c == hp.CameraModel(K, LENSES["opencv5"]["dist_coeffs"]) and c != f and c != "camera"


def test_zero_coefficients_are_exactly_the_pinhole():
    rng = np.random.default_rng(3)
    points = rng.uniform(-50, 50, (30, 3))
    R, t = rotation([0.2, 1, -0.3], 0.5), np.array([10.0, 5.0, 600.0])
    pinhole = (600.0, 610.0, 320.0, 240.0)
    uv = hp.CameraModel(K).project(points, R=R, t=t) + rng.normal(0, 0.5, (30, 2))
    for zeros in (np.zeros(4), np.zeros(5), np.zeros((1, 8)), np.zeros((14, 1))):
        a = hp.solve_pnp_ransac(points, uv, pinhole)
        b = hp.solve_pnp_ransac(points, uv, camera_matrix=K, dist_coeffs=zeros)
        np.testing.assert_array_equal(a.R, b.R)
        np.testing.assert_array_equal(a.t, b.t)
        np.testing.assert_array_equal(a.inliers, b.inliers)
        c = hp.pose_from_keypoints(uv, pinhole, points)
        d = hp.pose_from_keypoints(uv, hp.CameraModel(K, zeros), points)
        np.testing.assert_array_equal(c.R, d.R)
        np.testing.assert_array_equal(c.covariance, d.covariance)
        np.testing.assert_array_equal(hp.CameraModel(K, zeros).project(points, R=R, t=t),
                                      hp.CameraModel(K).project(points, R=R, t=t))


# --- poses through the lens ---------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(LENSES))
def test_pose_recovered_through_the_lens_and_wrong_without_it(name):
    lens = LENSES[name]
    camera, points, uv, R_gt, t_gt = corner_scene(lens)
    for R, t in [
        hp.epnp(points, uv, camera_matrix=K, **lens),
        hp.epnp(points, uv, camera),
        (lambda r: (r.R, r.t))(hp.solve_pnp_ransac(points, uv, camera_matrix=K, **lens)),
        (lambda r: (r.R, r.t))(hp.pose_from_keypoints(uv, camera, points)),
        (lambda r: (r.R, r.t))(hp.pose_from_keypoints(uv, keypoints_3d=points, camera_matrix=K, **lens)),
    ]:
        rot, rel = pose_error(R, t, R_gt, t_gt)
        assert np.degrees(1e-6) > rot and rel < 1e-6, (rot, rel)
    # The same pixels through the pinhole alone: visibly wrong (or no consensus at 3 px).
    r = hp.solve_pnp_ransac(points, uv, K, threshold_px=1e6)
    rot, rel = pose_error(r.R, r.t, R_gt, t_gt)
    assert rot > 0.5 or rel > 0.01, (rot, rel)
    R, t = hp.epnp(points, uv, K)
    rot, rel = pose_error(R, t, R_gt, t_gt)
    assert rot > 0.5 or rel > 0.01, (rot, rel)


def test_gate_and_rgbd_take_the_lens():
    lens = LENSES["opencv8"]
    camera, points, uv, R_gt, t_gt = corner_scene(lens)
    k = len(points)
    report = hp.gate_pose(R_gt, t_gt, points, np.ones(k, bool), camera, keypoints_xy=uv)
    assert report.accepted, report.rejection
    assert hp.gate_pose(R_gt, t_gt, points, np.ones(k, bool), camera_matrix=K, keypoints_xy=uv, **lens).accepted
    # RGB-D: a planar object facing the camera, so that the registered depth is one constant.
    R = rotation([0, 0, 1], 0.3)
    t = np.array([10.0, -5.0, 700.0])
    rng = np.random.default_rng(5)
    planar = np.c_[rng.uniform(-250, 250, (30, 2)) * [1, 0.75], np.zeros(30)]
    uv = camera.project(planar, R=R, t=t)
    assert uv.min() > -0.5 and (uv.max(0) < [W - 0.5, H - 0.5]).all()
    depth = np.full((H, W), 700.0, np.float32)
    r = hp.pose_from_keypoints(uv, keypoints_3d=planar, camera_matrix=K, depth=depth, **lens)
    assert r.success, r.error or r.rejection
    rot, rel = pose_error(r.R, r.t, R, t)
    assert rot < 1e-3 and rel < 1e-5, (rot, rel)


def test_estimate_pose_through_the_lens():
    lens = LENSES["opencv5"]
    camera, points, uv, R_gt, t_gt = corner_scene(lens, n=20, seed=2)
    # A detection around the middle of the image: keypoints inside its crop.
    rng = np.random.default_rng(4)
    p_cam = camera_points(rng, 20, z=(650, 850), reach=0.25)
    points = (p_cam - t_gt) @ R_gt
    uv = camera.project(p_cam)
    box = np.r_[uv.min(0) - 10, uv.max(0) - uv.min(0) + 20]
    codec = hp.HeatmapCodec(sigma=2.0)
    crop = hp.CropTransform.from_box(box, output_width=codec.input_width, output_height=codec.input_height)
    maps, _ = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    with_lens = hp.estimate_pose(maps, box, keypoints_3d=points, codec=codec, camera_matrix=K, **lens)
    assert with_lens.success, with_lens.error or with_lens.rejection
    rot, rel = pose_error(with_lens.R, with_lens.t, R_gt, t_gt)
    assert rot < 0.05 and rel < 1e-3, (rot, rel)
    same = hp.estimate_pose(maps, box, camera, points, codec=codec)
    np.testing.assert_array_equal(same.t, with_lens.t)
    batch = hp.estimate_pose(maps[None], box[None], camera, points, codec=codec)
    np.testing.assert_allclose(batch[0].t, with_lens.t, rtol=0, atol=1e-9)
    pinhole = hp.estimate_pose(maps, box, K, points, codec=codec)
    if pinhole.success:
        assert np.linalg.norm(pinhole.t - t_gt) > 10 * np.linalg.norm(with_lens.t - t_gt)


def test_crop_camera_keeps_the_lens():
    for lens in LENSES.values():
        camera = hp.CameraModel(K, **lens)
        crop = hp.CropTransform.from_box([200, 150, 120, 90], output_width=256, output_height=256)
        cropped = crop.crop_camera(camera)
        assert cropped.model == camera.model
        assert cropped == crop.crop_camera(camera_matrix=K, **lens)
        p = camera_points(np.random.default_rng(6), 20, reach=0.1)
        np.testing.assert_allclose(cropped.project(p), crop.image_to_crop(camera.project(p)), rtol=0, atol=1e-9)


def test_mspd_and_training_batches_through_a_lens():
    rng = np.random.default_rng(7)
    points = rng.uniform(-30, 30, (50, 3))
    R, t = np.eye(3), np.array([120.0, -80.0, 500.0])
    R2 = rotation([0, 1, 0], 0.01)
    a = hp.mspd_error(points, R2, t, R, t, K)
    assert a == hp.mspd_error(points, R2, t, R, t, camera_matrix=K, dist_coeffs=np.zeros(5))
    assert a == hp.mspd_error(points, R2, t, R, t, hp.CameraModel(K))
    model = hp.ObjectModel(points)
    assert model.mspd(R2, t, R, t, camera_matrix=K) == pytest.approx(a)
    for name in ("opencv5", "fisheye"):
        camera = hp.CameraModel(K, **LENSES[name])
        # Oracle: the max distance between the two poses' projections through the lens (no symmetry).
        expected = np.max(np.linalg.norm(camera.project(points, R2, t) - camera.project(points, R, t), axis=1))
        assert hp.mspd_error(points, R2, t, R, t, camera_matrix=K, **LENSES[name]) == pytest.approx(expected, abs=1e-9)
        assert model.mspd(R2, t, R, t, camera) == pytest.approx(expected, abs=1e-9)
    mesh = hp.synth.cylinder(50, 120, 16, 2)
    kp = np.array([[0, 0, 60.0], [0, 0, -60], [50, 0, 0], [0, 50, 0]])
    kw = dict(input_width=32, input_height=32, count=1)
    Kl = np.array([[572.4, 0, 325.3], [0, 573.6, 242.0], [0, 0, 1]])
    a = hp.synth.make_training_batch(mesh, kp, (572.4, 573.6, 325.3, 242.0), **kw)
    b = hp.synth.make_training_batch(mesh, kp, camera_matrix=Kl, dist_coeffs=np.zeros(5), **kw)
    np.testing.assert_array_equal(a["images"], b["images"])
    # Through a lens: the crop keypoints are the lens projections mapped into the crop box.
    lens = dict(dist_coeffs=np.array([-0.28, 0.07, 0.0006, -0.0004, -0.008]))
    c = hp.synth.make_training_batch(mesh, kp, camera_matrix=Kl, **lens, **kw)
    camera = hp.CameraModel(Kl, **lens)
    uv = camera.project(kp, c["R"][0], c["t"][0])
    crop = hp.CropTransform.from_box(c["boxes"][0], output_width=32, output_height=32, padding=1.15)
    np.testing.assert_allclose(crop.image_to_crop(uv), c["keypoints_crop"][0], atol=1e-9)
    # They are the lens's, not the pinhole's (the samples sit near the axis: small but clear).
    pin = hp.CameraModel(Kl).project(kp, c["R"][0], c["t"][0])
    assert np.max(np.abs(uv - pin)) > 1e-3


# --- pickling ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(LENSES) + ["pinhole"])
def test_camera_model_pickles(name):
    camera = hp.CameraModel(K, **LENSES.get(name, {}))
    back = pickle.loads(pickle.dumps(camera, protocol=pickle.HIGHEST_PROTOCOL))
    assert back == camera and back.model == camera.model
    p = camera_points(np.random.default_rng(8), 10)
    np.testing.assert_array_equal(back.project(p), camera.project(p))


def test_camera_model_crosses_a_spawned_process():
    cameras = [hp.CameraModel(K, **lens) for lens in LENSES.values()]
    p = camera_points(np.random.default_rng(9), 10)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        remote = pool.map(operator.methodcaller("project", p), cameras)
    for camera, uv in zip(cameras, remote):
        np.testing.assert_array_equal(uv, camera.project(p))


# --- bad input -----------------------------------------------------------------------------------

def test_bad_cameras_raise_value_errors_naming_the_argument():
    d5 = LENSES["opencv5"]["dist_coeffs"]
    cases = [
        (dict(camera_matrix=K, dist_coeffs=np.zeros(6)), r"dist_coeffs: expected 4, 5, 8, 12 or 14 values.*got 6"),
        (dict(camera_matrix=K, dist_coeffs=np.zeros(3)), r"dist_coeffs: expected 4, 5, 8, 12 or 14"),
        (dict(camera_matrix=K, dist_coeffs=np.zeros((2, 5))), r"dist_coeffs: expected a vector"),
        (dict(camera_matrix=K, dist_coeffs=[0, 0, np.nan, 0, 0]), r"dist_coeffs: p1 \(index 2\) is not finite"),
        (dict(camera_matrix=K, dist_coeffs=[-1e7, 0, 0, 0]), r"dist_coeffs: .*folds over at the image centre"),
        (dict(camera_matrix=K, fisheye=np.zeros(5)), r"fisheye: expected 4 values.*got 5"),
        (dict(camera_matrix=K, fisheye=[0, np.inf, 0, 0]), r"fisheye: k2 is not finite"),
        (dict(camera_matrix=K, dist_coeffs=d5, fisheye=np.zeros(4)), r"dist_coeffs .* or fisheye .* not both"),
        (dict(camera=K, camera_matrix=K), r"camera or camera_matrix .* not both"),
        (dict(camera=hp.CameraModel(K), dist_coeffs=d5), r"CameraModel, which carries its lens"),
        (dict(), r"no camera"),
        (dict(camera_matrix=np.eye(4)), r"camera_matrix: expected a 3x3 matrix.*\(4, 4\)"),
        (dict(camera_matrix=[600.0, 610, 320, 240]), r"camera_matrix: expected a 3x3 matrix"),
        (dict(camera_matrix=np.where(K == 600, np.nan, K)), r"camera_matrix: the values must be finite"),
        (dict(camera_matrix=K * 2), r"camera_matrix: expected \[\[fx, 0, cx\]"),
        (dict(camera_matrix=np.diag([-600.0, 610, 1])), r"camera_matrix: .*focal lengths must be positive"),
        (dict(camera=(1, 2, 3)), r"camera: expected \(fx, fy, cx, cy\)"),
    ]
    rng = np.random.default_rng(10)
    points = rng.uniform(-50, 50, (12, 3))
    uv = hp.CameraModel(K).project(points, R=np.eye(3), t=[0, 0, 600.0])
    calls = {
        "epnp": lambda **kw: hp.epnp(points, uv, **kw),
        "solve_pnp_ransac": lambda **kw: hp.solve_pnp_ransac(points, uv, **kw),
        "pose_from_keypoints": lambda **kw: hp.pose_from_keypoints(uv, keypoints_3d=points, **kw),
        "gate_pose": lambda **kw: hp.gate_pose(np.eye(3), [0, 0, 600.0], points, np.ones(12, bool), **kw),
        "CropTransform.crop_camera": lambda **kw: hp.CropTransform(0, 0, 1, 1, 256, 256).crop_camera(**kw),
    }
    for name, call in calls.items():
        for kwargs, message in cases:
            with pytest.raises(ValueError, match=message) as info:
                call(**kwargs)
            assert str(info.value).startswith(name + ":"), str(info.value)
    with pytest.raises(ValueError, match="CameraModel: dist_coeffs: expected 4, 5, 8, 12 or 14"):
        hp.CameraModel(K, np.zeros(7))
    with pytest.raises(TypeError):
        hp.CameraModel(K, dist_coeffs="k1")


def test_project_and_undistort_refuse_what_they_cannot_do():
    camera = hp.CameraModel(K, **LENSES["opencv5"])
    with pytest.raises(ValueError, match="point 1 .*z <= 0"):
        camera.project([[0, 0, 1.0], [0, 0, -1.0]])
    with pytest.raises(ValueError, match="give R and t together"):
        camera.project([[0, 0, 1.0]], R=np.eye(3))
    with pytest.raises(ValueError, match="image point 0 cannot be undistorted"):
        camera.undistort([[1e6, 1e6]])
    with pytest.raises(ValueError, match=r"points_2d: expected shape \(N, 2\)"):
        camera.undistort(np.zeros((3, 3)))


# --- against cv2 (Debian python3-opencv), when installed ---------------------------------------

@pytest.mark.parametrize("name", sorted(LENSES))
def test_against_cv2_project_and_undistort(name):
    cv2 = pytest.importorskip("cv2")
    lens = LENSES[name]
    camera = hp.CameraModel(K, **lens)
    p = camera_points(np.random.default_rng(11), 100)
    rvec, tvec = np.zeros(3), np.zeros(3)
    if "fisheye" in lens:
        expected, _ = cv2.fisheye.projectPoints(p.reshape(-1, 1, 3), rvec, tvec, K, lens["fisheye"])
    else:
        expected, _ = cv2.projectPoints(p, rvec, tvec, K, lens["dist_coeffs"])
    uv = camera.project(p)
    assert np.abs(uv - expected.reshape(-1, 2)).max() < 1e-9
    rays = p[:, :2] / p[:, 2:]
    if "fisheye" in lens:
        undist = cv2.fisheye.undistortPoints(uv.reshape(-1, 1, 2), K, lens["fisheye"]).reshape(-1, 2)
        tolerance = 1e-6  # cv::fisheye stops at 1e-8 in theta (10 iterations)
    else:
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 500, 1e-15)
        undist = cv2.undistortPointsIter(uv.reshape(-1, 1, 2), K, lens["dist_coeffs"], None, None, criteria).reshape(-1, 2)
        tolerance = 1e-7
    assert np.abs(undist - rays).max() < tolerance  # cv2's own accuracy
    assert np.abs(camera.undistort(uv) - undist).max() < tolerance
    assert np.abs(camera.undistort(uv) - rays).max() < 1e-9  # heatpose's: to 1e-9 px


@pytest.mark.parametrize("name", ["opencv5", "opencv8", "opencv14"])
def test_against_cv2_solve_pnp(name):
    cv2 = pytest.importorskip("cv2")
    lens = LENSES[name]
    camera, points, uv, R_gt, t_gt = corner_scene(lens, n=30, seed=12)
    # Noise-free: both recover the truth.
    ok, rvec, tvec = cv2.solvePnP(points, uv, K, lens["dist_coeffs"], flags=cv2.SOLVEPNP_ITERATIVE)
    assert ok
    R_cv = cv2.Rodrigues(rvec)[0]
    r = hp.solve_pnp_ransac(points, uv, camera_matrix=K, **lens)
    for R, t in [(R_cv, tvec.ravel()), (r.R, r.t)]:
        rot, rel = pose_error(R, t, R_gt, t_gt)
        assert rot < np.degrees(1e-6) and rel < 1e-6, (rot, rel)
    # 0.5 px noise: both minimise the image-px reprojection error (heatpose to first order through
    # each point's lens Jacobian), so they agree far below the noise's effect on the pose.
    noisy = uv + np.random.default_rng(13).normal(0, 0.5, uv.shape)
    ok, rvec, tvec = cv2.solvePnP(points, noisy, K, lens["dist_coeffs"], flags=cv2.SOLVEPNP_ITERATIVE)
    r = hp.solve_pnp_ransac(points, noisy, camera_matrix=K, threshold_px=5.0, **lens)
    assert r.success and r.num_inliers == len(points)
    rot_cv, rel_cv = pose_error(cv2.Rodrigues(rvec)[0], tvec.ravel(), R_gt, t_gt)
    rot, rel = pose_error(r.R, r.t, cv2.Rodrigues(rvec)[0], tvec.ravel())
    assert rot < 0.05 * max(rot_cv, 1e-3) + 1e-4 and rel < 0.05 * max(rel_cv, 1e-5) + 1e-6, (rot, rel, rot_cv, rel_cv)
    # And the reprojection errors through cv2's own projection agree.
    def rms(R, t):
        proj, _ = cv2.projectPoints(points, cv2.Rodrigues(R)[0], t, K, lens["dist_coeffs"])
        return np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - noisy) ** 2, 1)))
    assert rms(r.R, r.t) < rms(cv2.Rodrigues(rvec)[0], tvec.ravel()) * 1.001


def test_against_cv2_fisheye_pose():
    cv2 = pytest.importorskip("cv2")
    lens = LENSES["fisheye"]
    camera, points, uv, R_gt, t_gt = corner_scene(lens, n=30, seed=14)
    # cv2 has no fisheye solvePnP in 4.6: undistort with cv2.fisheye, then solve on the rays.
    rays = cv2.fisheye.undistortPoints(uv.reshape(-1, 1, 2), K, lens["fisheye"]).reshape(-1, 2)
    ok, rvec, tvec = cv2.solvePnP(points, rays, np.eye(3), None, flags=cv2.SOLVEPNP_ITERATIVE)
    r = hp.solve_pnp_ransac(points, uv, camera_matrix=K, **lens)
    rot, rel = pose_error(r.R, r.t, cv2.Rodrigues(rvec)[0], tvec.ravel())
    assert rot < 1e-4 and rel < 1e-6, (rot, rel)
    rot, rel = pose_error(r.R, r.t, R_gt, t_gt)
    assert rot < np.degrees(1e-6) and rel < 1e-6
