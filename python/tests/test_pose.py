"""PnP, PnP + RANSAC and heatmaps -> pose, on scenes whose truth is known."""
import numpy as np
import pytest

import heatpose as hp

CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)  # LINEMOD's intrinsics
K = np.array([[CAMERA[0], 0, CAMERA[2]], [0, CAMERA[1], CAMERA[3]], [0, 0, 1]])


def rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def project(points, R, t):
    x = points @ R.T + t
    return np.c_[CAMERA[0] * x[:, 0] / x[:, 2] + CAMERA[2], CAMERA[1] * x[:, 1] / x[:, 2] + CAMERA[3]]


@pytest.fixture
def scene():
    rng = np.random.default_rng(11)
    points = rng.uniform(-60, 60, size=(40, 3))
    R, t = rotation(rng), np.array([15.0, -25.0, 700.0])
    return points, R, t, project(points, R, t)


def test_epnp_recovers_an_exact_pose(scene):
    points, R, t, uv = scene
    R_est, t_est = hp.epnp(points, uv, CAMERA)
    np.testing.assert_allclose(R_est, R, atol=1e-9)
    np.testing.assert_allclose(t_est, t, atol=1e-6)
    R_k, t_k = hp.epnp(points, uv, K)  # a 3x3 intrinsic matrix works too
    np.testing.assert_allclose(t_k, t_est, atol=1e-9)


def test_ransac_ignores_outliers(scene):
    points, R, t, uv = scene
    noisy = uv + np.random.default_rng(4).normal(scale=0.3, size=uv.shape)
    noisy[:12] += 80  # 30% gross outliers
    for solver in ("p3p", "epnp"):
        r = hp.solve_pnp_ransac(points, noisy, CAMERA, threshold_px=3.0, solver=solver)
        assert r.success and bool(r)
        assert not r.inliers[:12].any() and r.inliers[12:].sum() >= 26
        assert hp.rotation_error_deg(r.R, R) < 0.5
        assert np.linalg.norm(r.t - t) < 5.0
    again = hp.solve_pnp_ransac(points, noisy, CAMERA, threshold_px=3.0)
    np.testing.assert_array_equal(again.R, hp.solve_pnp_ransac(points, noisy, CAMERA, threshold_px=3.0).R)


def test_pnp_failures_and_bad_input(scene):
    points, R, t, uv = scene
    garbage = np.random.default_rng(5).uniform(0, 640, size=uv.shape)
    r = hp.solve_pnp_ransac(points, garbage, CAMERA, threshold_px=1.0,
                            options=hp.PnpRansacOptions(ransac=hp.RansacOptions(max_iterations=200)))
    assert r.success is False or r.num_inliers < 10
    with pytest.raises(ValueError, match="rows"):
        hp.solve_pnp_ransac(points, uv[:10], CAMERA)
    with pytest.raises(ValueError, match="threshold"):
        hp.solve_pnp_ransac(points, uv, CAMERA, threshold_px=-1.0)
    with pytest.raises(ValueError, match="camera"):
        hp.epnp(points, uv, (1, 2, 3))
    with pytest.raises(hp.PoseError):
        hp.epnp(np.zeros((6, 3)), uv[:6], CAMERA)
    bad = uv.copy()
    bad[0, 0] = np.inf
    with pytest.raises(ValueError):
        hp.epnp(points, bad, CAMERA)


def detection(points, R, t, codec, jitter=0.0, rng=None):
    """The crop of the object's projected box and the clean target maps of its keypoints."""
    uv = project(points, R, t)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    box = np.r_[lo - 10, hi - lo + 20]
    if jitter:
        box[:2] += rng.uniform(-jitter, jitter, size=2)
    crop = hp.CropTransform.from_box(box, output_width=codec.input_width, output_height=codec.input_height)
    maps, _ = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    return box, crop, maps


def test_estimate_pose_from_target_maps(scene):
    points, R, t, _ = scene
    codec = hp.HeatmapCodec()
    keypoints = points[:20]
    box, crop, maps = detection(keypoints, R, t, codec)
    for how in (box, crop):
        r = hp.estimate_pose(maps, how, CAMERA, keypoints, codec=codec)
        assert r.success, r.error
        assert hp.rotation_error_deg(r.R, R) < 0.2 and np.linalg.norm(r.t - t) < 2.0
        assert r.rejection == "accepted" and r.num_inliers == 20 and r.keypoints.xy.shape == (20, 2)
    paper = hp.estimate_pose(maps, box, CAMERA, keypoints, options=hp.PipelineOptions.paper(codec))
    assert paper.success and hp.rotation_error_deg(paper.R, R) < 2.0
    # RGB-D: a depth map that measures the keypoints' depth exactly.
    depth = np.zeros((480, 640), dtype=np.float32)
    uv = project(keypoints, R, t)
    z = (keypoints @ R.T + t)[:, 2]
    for (u, v), d in zip(np.round(uv).astype(int), z):
        depth[v - 2 : v + 3, u - 2 : u + 3] = d
    rgbd = hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec, depth=depth)
    assert rgbd.success and np.linalg.norm(rgbd.t - t) < 3.0 and rgbd.depth_inliers.sum() >= 15


def test_the_pipeline_decodes_with_its_codec(scene):
    points, R, t, _ = scene
    codec = hp.HeatmapCodec()
    keypoints = points[:20]
    box, _, maps = detection(keypoints, R, t, codec)
    argmax_codec = codec.replace(decoding=hp.DecodeOptions(refinement="argmax"))
    via_arg = hp.estimate_pose(maps, box, CAMERA, keypoints, codec=argmax_codec)
    via_options = hp.estimate_pose(maps, box, CAMERA, keypoints, options=hp.PipelineOptions(codec=argmax_codec))
    np.testing.assert_array_equal(via_arg.keypoints.xy, via_options.keypoints.xy)
    dark = hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec)
    assert not np.array_equal(dark.keypoints.xy, via_arg.keypoints.xy)
    # paper(codec): the codec's grid with the paper's argmax
    small = hp.HeatmapCodec(input_width=128, input_height=128, heatmap_width=32, heatmap_height=32, sigma=1.5)
    paper = hp.PipelineOptions.paper(small)
    assert paper.codec.input_width == 128 and paper.codec.sigma == 1.5 and paper.codec.decoding.refinement == "argmax"
    assert paper.min_keypoint_score == 0 and hp.PipelineOptions().min_keypoint_score == 0.1
    # codec= and a different options.codec: an error, not a silent replacement of paper()'s decoder
    with pytest.raises(ValueError, match="codec= and options.codec differ"):
        hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec, options=hp.PipelineOptions.paper())
    same = hp.estimate_pose(maps, box, CAMERA, keypoints, codec=argmax_codec,
                            options=hp.PipelineOptions(codec=argmax_codec))
    np.testing.assert_array_equal(same.keypoints.xy, via_arg.keypoints.xy)
    with pytest.raises(ValueError, match="min_keypoint_score"):
        hp.PipelineOptions(min_keypoint_score=float("nan"))


def test_batched_estimate_pose_equals_one_by_one(scene):
    points, R, t, _ = scene
    codec = hp.HeatmapCodec()
    keypoints = points[:20]
    rng = np.random.default_rng(8)
    boxes, maps = [], []
    for _ in range(5):
        box, _, m = detection(keypoints, R, t + rng.normal(scale=20, size=3), codec, jitter=5, rng=rng)
        boxes.append(box)
        maps.append(m)
    batch = hp.estimate_pose(np.stack(maps), np.stack(boxes), CAMERA, keypoints, codec=codec, threads=2)
    assert len(batch) == 5
    for b, box, m in zip(batch, boxes, maps):
        one = hp.estimate_pose(m, box, CAMERA, keypoints, codec=codec)
        assert b.success and one.success
        np.testing.assert_array_equal(b.R, one.R)
        np.testing.assert_array_equal(b.t, one.t)


def test_estimate_pose_rejects_garbage_and_bad_calls(scene):
    points, R, t, _ = scene
    codec = hp.HeatmapCodec()
    keypoints = points[:20]
    box, _, maps = detection(keypoints, R, t, codec)
    rng = np.random.default_rng(9)
    garbage, _ = hp.render_heatmaps(codec, rng.uniform(0, 256, size=(20, 2)))
    r = hp.estimate_pose(garbage, box, CAMERA, keypoints, codec=codec)
    assert not r.success and r.error
    with pytest.raises(ValueError, match="box"):
        hp.estimate_pose(maps, (1, 2, 3), CAMERA, keypoints, codec=codec)
    with pytest.raises(ValueError, match="zero or negative size"):
        hp.estimate_pose(maps, (10, 10, 0, 50), CAMERA, keypoints, codec=codec)
    with pytest.raises(ValueError):
        hp.estimate_pose(maps, box, CAMERA, keypoints[:5], codec=codec)
    with pytest.raises(TypeError, match="options must be a heatpose.PipelineOptions"):
        hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec, options="paper")
    with pytest.raises(ValueError, match="threshold_heatmap_px"):  # C++ validate(), the field named
        o = hp.PipelineOptions()
        o.pose.pnp.threshold_px = 5.0
        hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec, options=o)
    with pytest.raises(ValueError, match="boxes"):
        hp.estimate_pose(np.stack([maps, maps]), [box], CAMERA, keypoints, codec=codec)


def test_convention_mismatches_never_give_a_wrong_success():
    """The mistakes between a network's conventions and the call: errors naming both sides, or
    rejections by the validity gate; 0 of 20 detections each a wrong pose reported as success."""
    rng = np.random.default_rng(21)
    keypoints = rng.uniform(-60, 60, size=(20, 3))
    codec = hp.HeatmapCodec()
    right = lambda r, R, t: hp.rotation_error_deg(r.R, R) < 5 and np.linalg.norm(r.t - t) < 20
    wrong = {"transposed": 0, "corners": 0, "reversed": 0}
    for _ in range(20):
        R, t = rotation(rng), np.r_[rng.uniform(-60, 60, 2), rng.uniform(600, 900)]
        box, crop, maps = detection(keypoints, R, t, codec)
        base = hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec)
        assert base.success and right(base, R, t), base.error
        # A crop made at 128 px for a 256 px codec: an error naming both sizes.
        with pytest.raises(ValueError, match="128x128.*256x256"):
            hp.estimate_pose(maps, hp.CropTransform.from_box(box, output_width=128, output_height=128), CAMERA, keypoints, codec=codec)
        # Maps read transposed, corners read as (x, y, w, h), the 3D keypoints in reverse order.
        x1, y1, w, h = box
        corners = np.r_[x1, y1, x1 + w, y1 + h]
        for name, r in (
            ("transposed", hp.estimate_pose(maps.transpose(0, 2, 1), box, CAMERA, keypoints, codec=codec)),
            ("corners", hp.estimate_pose(maps, corners, CAMERA, keypoints, codec=codec)),
            ("reversed", hp.estimate_pose(maps, box, CAMERA, keypoints[::-1], codec=codec)),
        ):
            wrong[name] += int(r.success and not right(r, R, t))
        named = hp.estimate_pose(maps, corners, CAMERA, keypoints, codec=codec, box_format="xyxy")
        assert named.success and right(named, R, t)
    assert wrong == {"transposed": 0, "corners": 0, "reversed": 0}
    with pytest.raises(ValueError, match="box_format"):
        hp.estimate_pose(maps, box, CAMERA, keypoints, codec=codec, box_format="yxhw")


def test_pose_from_keypoints_and_the_gate_on_any_pose(scene):
    points, R, t, uv = scene
    rng = np.random.default_rng(3)
    cov = np.tile(np.diag([0.8**2, 0.5**2]), (len(points), 1, 1))
    noisy = uv + rng.normal(size=uv.shape) * [0.8, 0.5]
    r = hp.pose_from_keypoints(noisy, CAMERA, points, covariances=cov)
    assert r.success, r.error
    assert r.covariance.shape == (6, 6) and np.allclose(r.covariance, r.covariance.T)
    assert np.allclose(r.rotation_std_deg, np.degrees(np.sqrt(np.diag(r.covariance)[:3])))
    assert np.allclose(r.translation_std, np.sqrt(np.diag(r.covariance)[3:]))
    # The truth is within its uncertainty (chi-square(6): P(d^2 > 30) ~ 4e-5).
    w = np.array(hp.rotation_error_deg(R, r.R))  # magnitude only: use the full vector below
    ang = R @ r.R.T
    axis = np.array([ang[2, 1] - ang[1, 2], ang[0, 2] - ang[2, 0], ang[1, 0] - ang[0, 1]]) / 2
    e = np.r_[axis, t - r.t]  # small angles: sin ~ angle
    assert e @ np.linalg.solve(r.covariance, e) < 30 and w < 1
    # information instead of covariances: the same pose.
    same = hp.pose_from_keypoints(noisy, CAMERA, points, information=np.linalg.inv(cov))
    np.testing.assert_allclose(same.R, r.R, atol=1e-12)
    # Missing keypoints are skipped; K below the minimum is an error naming both.
    valid = np.ones(len(points), dtype=bool)
    valid[:5] = False
    part = hp.pose_from_keypoints(noisy, CAMERA, points, valid=valid)
    assert part.success and part.num_used == len(points) - 5 and not part.used[:5].any()
    with pytest.raises(ValueError, match="K = 3 keypoints, fewer than min_keypoints = 6"):
        hp.pose_from_keypoints(noisy[:3], CAMERA, points[:3])
    with pytest.raises(ValueError, match="information or covariances"):
        hp.pose_from_keypoints(noisy, CAMERA, points, information=cov, covariances=cov)
    # An uncertainty limit below the pose's own: rejected by the gate, not an exception.
    strict = hp.pose_from_keypoints(noisy, CAMERA, points, covariances=cov,
                                    options=hp.KeypointPoseOptions(gate=hp.PoseGateOptions(max_translation_std=1e-3)))
    assert not strict.success and strict.rejection.startswith("the pose is more uncertain")
    # The gate on any pose: the truth passes, the mirror check sees a mirrored pattern.
    report = hp.gate_pose(r.R, r.t, points, r.inliers, CAMERA, keypoints_xy=noisy, information=np.linalg.inv(cov))
    assert report.accepted and report.quality == pytest.approx(1.0) and report.mirror_ratio > 1
    assert report.scale_ratio <= 1 and report.image_scale > 0
    mirrored = np.c_[uv[:, 0], 2 * uv[:, 1].mean() - uv[:, 1]]  # flipped upside down
    flipped = hp.pose_from_keypoints(mirrored, CAMERA, points,
                                     options=hp.KeypointPoseOptions(pnp=hp.PnpRansacOptions(threshold_px=8.0)))
    assert not flipped.success


def test_signed_head_maps_decode_at_the_default_options(scene):
    """An MSE-trained head's maps: a positive peak over small negative noise, clipped nowhere."""
    points, R, t, _ = scene
    codec = hp.HeatmapCodec()
    keypoints = points[:20]
    _, _, maps = detection(keypoints, R, t, codec)
    rng = np.random.default_rng(17)
    signed = (maps + rng.normal(scale=0.05, size=maps.shape)).astype(np.float32)
    assert (signed < 0).mean() > 0.3
    for preset in (hp.PipelineOptions(codec=codec), hp.PipelineOptions.paper(codec)):
        r = hp.estimate_pose(signed, hp.CropTransform.from_box(detection(keypoints, R, t, codec)[0]), CAMERA,
                             keypoints, options=preset)
        assert r.success, r.error
        assert r.keypoints.valid.mean() >= 0.99
        assert hp.rotation_error_deg(r.R, R) < 2.0 and np.linalg.norm(r.t - t) < 10.0
    decoded = hp.decode_heatmaps(codec, signed)
    assert decoded.valid.mean() >= 0.99
    # The old absolute rule is one keyword away; a mostly negative map still fails.
    strict = hp.decode_heatmaps(codec, signed, negative_tolerance=0.0)
    assert strict.valid.mean() < 0.5
    negative = np.full((1, 64, 64), -0.5, dtype=np.float32)
    negative[0, 30, 30] = 0.1
    assert not hp.decode_heatmaps(codec, negative).valid[0]


def test_the_gate_rejects_poses_the_keypoints_do_not_determine(scene):
    """Keypoints at random in a 24 px box (a barely trained network's peaks): some far, tiny pose
    explains them within 20 px; its covariance says the data do not determine it (default limits)."""
    points, _, _, _ = scene
    loose_gate = hp.PoseGateOptions(max_rotation_std_deg=0, max_relative_depth_std=0)
    rejected = 0
    for seed in range(6):
        uv = np.array([CAMERA[2], CAMERA[3]]) + np.random.default_rng(seed).uniform(-12, 12, size=(len(points), 2))
        loose = hp.pose_from_keypoints(uv, CAMERA, points, options=hp.KeypointPoseOptions(
            pnp=hp.PnpRansacOptions(threshold_px=20.0), gate=loose_gate))
        gated = hp.pose_from_keypoints(uv, CAMERA, points, options=hp.KeypointPoseOptions(
            pnp=hp.PnpRansacOptions(threshold_px=20.0)))
        assert not gated.success
        if loose.success:
            assert loose.rotation_std_deg.max() > 30 or loose.translation_std[2] / loose.t[2] > 0.25
            rejected += gated.rejection == "the pose is more uncertain than allowed"
    assert rejected >= 4
