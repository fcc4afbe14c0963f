"""Pickle, copy and deepcopy of every value type; spawn workers (multiprocessing, a torch DataLoader)
that receive a codec, a mesh, a crop and a camera, render targets and decode them; read-only views;
the inputs training code has (float64 maps, tensors that require grad, a CUDA tensor's message)."""
import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import heatpose as hp

CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)
K = np.array([[CAMERA[0], 0, CAMERA[2]], [0, CAMERA[1], CAMERA[3]], [0, 0, 1]])
R0 = np.array([[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]])
T0 = np.array([10.0, -20.0, 700.0])


def round_trip(value):
    return pickle.loads(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))


def fields(value, names):
    return {name: getattr(value, name) for name in names}


def assert_same_fields(a, b, names):
    for name in names:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape, name
            np.testing.assert_array_equal(x, y, err_msg=name)
        else:
            assert x == y, name


def copies(value):
    """The pickled copy (every protocol), copy.copy and copy.deepcopy."""
    out = [pickle.loads(pickle.dumps(value, protocol=p)) for p in range(2, pickle.HIGHEST_PROTOCOL + 1)]
    return out + [copy.copy(value), copy.deepcopy(value)]


CODEC_FIELDS = ["input_width", "input_height", "heatmap_width", "heatmap_height", "sigma", "alignment", "truncation"]
CROP_FIELDS = ["left", "top", "scale_x", "scale_y", "width", "height"]
MESH_FIELDS = ["vertices", "faces", "normals", "colors", "uvs", "num_vertices", "num_faces"]
DECODED_FIELDS = ["xy", "xy_hm", "covariance", "score", "valid", "on_border", "reason", "peak_hm", "plateau_pixels"]
PNP_FIELDS = ["success", "R", "t", "inliers", "num_inliers", "iterations", "local_optimizations", "inlier_rms_px",
              "error", "error_code"]
POSE_FIELDS = [
    "success", "R", "t", "covariance", "rotation_std_deg", "translation_std", "quality", "threshold_px",
    "inlier_rms_px", "num_used", "num_inliers", "iterations", "used", "inliers", "depth_inliers", "rejection",
    "error", "error_code",
]
TIMING_FIELDS = ["decode_us", "ransac_us", "depth_us", "total_us"]
GATE_FIELDS = ["accepted", "rejection", "quality", "inlier_fraction", "spread_ratio", "mirror_ratio", "scale_ratio",
               "image_scale"]


@pytest.fixture(scope="module")
def scene():
    codec = hp.HeatmapCodec(input_width=128, input_height=128, heatmap_width=32, heatmap_height=32, sigma=1.5)
    mesh = hp.synth.demo_object()
    keypoints = mesh.vertices[hp.farthest_point_sampling(mesh.vertices, 8)]
    x = keypoints @ R0.T + T0
    uv = np.c_[CAMERA[0] * x[:, 0] / x[:, 2] + CAMERA[2], CAMERA[1] * x[:, 1] / x[:, 2] + CAMERA[3]]
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    crop = hp.CropTransform.from_box(np.r_[lo - 10, hi - lo + 20], output_width=codec.input_width,
                                     output_height=codec.input_height)
    maps, _ = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    return codec, mesh, keypoints, uv, crop, maps


def test_codec_crop_and_camera_round_trip(scene):
    codec, _, _, _, crop, _ = scene
    corner = hp.HeatmapCodec(input_width=192, input_height=256, heatmap_width=48, heatmap_height=64, sigma=2.5,
                             alignment="corner", truncation=4.0, target=hp.HeatmapTargetOptions(peak_on_pixel=True),
                             decoding=hp.DecodeOptions(refinement="argmax", min_score=0.2))
    for value in (codec, corner):
        for back in copies(value):
            assert back == value
            assert_same_fields(back, value, CODEC_FIELDS)
    back = round_trip(corner)  # the codec's target and decoding travel with it
    assert back.target.peak_on_pixel and back.decoding.refinement == "argmax" and back.decoding.min_score == 0.2
    assert back != codec
    for back in copies(crop):
        assert back == crop and hash(back) == hash(crop)
        assert_same_fields(back, crop, CROP_FIELDS)
        np.testing.assert_array_equal(back.image_to_crop([[300.0, 200.0]]), crop.image_to_crop([[300.0, 200.0]]))
    for camera in (hp.CameraModel(K), hp.CameraModel(K, dist_coeffs=[0.1, -0.05, 1e-3, 2e-3, 0.01]),
                   hp.CameraModel(K, fisheye=[0.1, 0.01, 0.0, 0.0])):
        for back in copies(camera):
            assert back == camera and repr(back) == repr(camera)
    # a CameraModel pickled by an earlier build (unversioned state) still loads
    old = hp.CameraModel.__new__(hp.CameraModel)
    old.__setstate__(("opencv", CAMERA, [0.1, 0.0, 0.0, 0.0]))
    assert old == hp.CameraModel(K, dist_coeffs=[0.1, 0.0, 0.0, 0.0])


def test_mesh_round_trip_and_deepcopy_independence(scene, tmp_path):
    _, mesh, _, _, _, _ = scene
    for back in copies(mesh):
        assert_same_fields(back, mesh, MESH_FIELDS)
    # attributes travel too
    path = tmp_path / "m.ply"
    rich = hp.Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    hp.write_ply(str(path), rich)
    back = round_trip(hp.read_mesh(str(path), read_normals=True, read_colors=True, read_uvs=True))
    assert_same_fields(back, rich, ["vertices", "faces"])
    deep = copy.deepcopy(mesh)
    deep.vertices = deep.vertices * 2
    np.testing.assert_array_equal(deep.vertices, 2 * mesh.vertices)  # the original is untouched
    assert not np.shares_memory(deep.vertices, mesh.vertices)


def test_object_model_answers_the_same_after_a_round_trip(scene):
    _, mesh, _, _, _, _ = scene
    syms = hp.symmetry_transformations(continuous=[((0, 0, 1), (0, 0, 0))], max_sym_disc_step=0.5)
    c, s = np.cos(0.06), np.sin(0.06)
    R_est = R0 @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    t_est = T0 + [1.0, -2.0, 3.0]
    for model in (hp.ObjectModel(mesh.vertices), hp.ObjectModel(mesh.vertices[::7], symmetric=True, symmetries=syms)):
        for back in copies(model):
            assert back.size == model.size and back.symmetric == model.symmetric
            assert back.diameter == model.diameter
            np.testing.assert_array_equal(back.points, model.points)
            np.testing.assert_array_equal(back.symmetries, model.symmetries)
            for metric in ("add", "adds", "add_or_adds", "mssd"):  # bit for bit
                assert getattr(back, metric)(R_est, t_est, R0, T0) == getattr(model, metric)(R_est, t_est, R0, T0)
            assert back.mspd(R_est, t_est, R0, T0, CAMERA) == model.mspd(R_est, t_est, R0, T0, CAMERA)


def test_results_round_trip(scene):
    codec, _, keypoints, uv, crop, maps = scene
    decoded = hp.decode_heatmaps(codec, maps)
    batch = hp.decode_heatmaps(codec, np.stack([maps, maps]))
    for value in (decoded, batch):
        for back in copies(value):
            assert_same_fields(back, value, DECODED_FIELDS)
    deep = copy.deepcopy(decoded)
    deep.xy[0, 0] = -1.0
    assert decoded.xy[0, 0] != -1.0

    pnp = hp.solve_pnp_ransac(keypoints, uv, CAMERA)
    failed = hp.solve_pnp_ransac(keypoints[:6], np.random.default_rng(1).uniform(0, 600, (6, 2)), CAMERA,
                                 options=hp.PnpRansacOptions(threshold_px=0.01,
                                                             ransac=hp.RansacOptions(max_iterations=20)))
    assert not failed and failed.error_code == "no consensus"
    for value in (pnp, failed):
        for back in copies(value):
            assert_same_fields(back, value, PNP_FIELDS)
            assert bool(back) == bool(value)

    pose = hp.estimate_pose(maps, crop, CAMERA, keypoints, codec=codec)
    assert pose.success
    from_kp = hp.pose_from_keypoints(uv, CAMERA, keypoints)
    assert type(pose) is hp.PipelineResult and type(from_kp) is hp.KeypointPoseResult
    for value in (pose, from_kp):
        for back in copies(value):
            assert type(back) is type(value)
            assert_same_fields(back, value, POSE_FIELDS)
            assert_same_fields(back.timings, value.timings, TIMING_FIELDS)
    for back in copies(pose):
        assert_same_fields(back.keypoints, pose.keypoints, DECODED_FIELDS)
    assert pose.keypoints.xy.shape == (len(keypoints), 2)
    # the arrays are read-only views of the result: a write raises instead of vanishing
    for name in ("R", "t", "covariance", "inliers", "used"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(pose, name)[0] = 0
    R = pose.R
    del pose  # the view keeps its result alive
    assert np.isfinite(R).all() and abs(np.linalg.det(R) - 1) < 1e-9

    pose = from_kp
    gate = hp.gate_pose(pose.R, pose.t, keypoints, pose.inliers, CAMERA, keypoints_xy=uv)
    rejected = hp.gate_pose(pose.R, -pose.t, keypoints, pose.inliers, CAMERA)
    for value in (gate, rejected):
        for back in copies(value):
            assert_same_fields(back, value, GATE_FIELDS)
    assert not rejected.accepted


OPTIONS = ["DecodeOptions", "HeatmapTargetOptions", "HeatmapCodec", "RansacOptions", "RefineOptions",
           "PnpRansacOptions", "RigidRansacOptions", "PoseGateOptions", "KeypointPoseOptions", "DepthOptions",
           "PipelineOptions", "CropOptions", "CpsOptions", "MeshReadOptions", "FpsOptions", "SurfaceSampleOptions",
           "VsdOptions", "CmDegreeOptions"]


@pytest.mark.parametrize("name", OPTIONS + ["TrainingSampleOptions"])
def test_options_round_trip_with_every_field(name):
    cls = getattr(hp, name) if hasattr(hp, name) else getattr(hp.synth, name)
    default = cls()
    assert cls._fields and all(hasattr(default, f) for f in cls._fields)
    assert repr(default).startswith(name + "(") and all(f + "=" in repr(default) for f in cls._fields)
    for back in copies(default):
        assert type(back) is cls and back == default
    changed = copy.deepcopy(default)
    first = cls._fields[0]
    value = getattr(changed, first)
    if isinstance(value, bool):
        setattr(changed, first, not value)
    elif isinstance(value, (int, float)):
        setattr(changed, first, value + 1 if isinstance(value, int) else value * 0.5)
    if getattr(changed, first) != getattr(default, first):
        assert changed != default and cls() == default  # the copy is independent
        for back in copies(changed):
            assert back == changed
    state = default.__getstate__()
    assert state[0] == 1 and set(state[1]) == set(cls._fields)


def test_options_nest_validate_and_name_the_field():
    o = hp.PipelineOptions.paper()
    assert o.codec.decoding.refinement == "argmax" and o.pose.pnp.solver == "epnp"
    assert o.pose.pnp.ransac.max_iterations == 100 and o.pose.drop_duplicate_pixels
    o.pose.gate.image_width = 640  # nested attributes write into the parent
    o.codec.decoding.negative_tolerance = 0.5
    assert o.pose.gate.image_width == 640 and o.codec.decoding.negative_tolerance == 0.5
    back = round_trip(o)
    assert back == o and back.pose.gate.image_width == 640 and back != hp.PipelineOptions.paper()
    nested = hp.PipelineOptions(pose=hp.KeypointPoseOptions(gate=hp.PoseGateOptions(min_inliers=8)),
                                codec=hp.HeatmapCodec(decoding=hp.DecodeOptions(refinement="soft_argmax")))
    assert nested.pose.gate.min_inliers == 8 and nested.codec.decoding.refinement == "soft_argmax"
    assert hp.DecodeOptions(min_score=0.2).replace(min_score=0.3).min_score == 0.3
    with pytest.raises(ValueError, match="min_variance"):
        hp.DecodeOptions(min_variance=-1.0)
    with pytest.raises(ValueError, match="refinement must be 'dark', 'argmax'"):
        hp.DecodeOptions(refinement="gaussian")
    with pytest.raises(TypeError, match="has no option 'nonsense'"):
        hp.RansacOptions(nonsense=1)
    with pytest.raises(TypeError, match="max_iterations expects int, got float"):
        hp.RansacOptions(max_iterations=2.5)
    with pytest.raises(ValueError, match="confidence"):
        hp.RansacOptions(confidence=1.5)
    with pytest.raises(ValueError, match="PoseGateOptions: gate.min_inliers must be >= 4"):
        hp.PipelineOptions(pose=hp.KeypointPoseOptions(gate=hp.PoseGateOptions(min_inliers=-1)))
    bad = hp.PipelineOptions()
    bad.pose.gate.min_inliers = -1  # attribute writes are checked where the options are used
    with pytest.raises(ValueError, match="pose.gate.min_inliers"):
        bad.validate()
    # an options object and its fields as keywords are the same call
    points = np.random.default_rng(3).normal(size=(500, 3)) * [30.0, 20.0, 10.0]
    np.testing.assert_array_equal(hp.curvature_point_sampling(points, 8, hp.CpsOptions(mode="top_k", knn=20)),
                                  hp.curvature_point_sampling(points, 8, mode="top_k", knn=20))
    mesh = hp.synth.demo_object()
    kw = dict(input_width=32, input_height=32, count=2, seed=5)
    by_object = hp.synth.make_training_batch(mesh, points[:8], CAMERA, options=hp.synth.TrainingSampleOptions(
        box_jitter=0.0, z_min=800.0, z_max=900.0), **kw)
    by_keyword = hp.synth.make_training_batch(mesh, points[:8], CAMERA, box_jitter=0.0, z_min=800.0, z_max=900.0, **kw)
    for key in by_object:
        np.testing.assert_array_equal(by_object[key], by_keyword[key])
    assert ((by_object["t"][:, 2] >= 800) & (by_object["t"][:, 2] <= 900)).all()
    np.testing.assert_array_equal(hp.farthest_point_sampling(points, 6, hp.FpsOptions(start_index=3)),
                                  hp.farthest_point_sampling(points, 6, start_index=3))
    vsd = hp.VsdOptions(taus=[0.1, 0.2])
    assert vsd.taus == (0.1, 0.2)  # a tuple: an in-place append raises instead of changing a copy
    with pytest.raises(AttributeError):
        vsd.taus.append(0.3)  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match=r"taus\[1\] must be finite and > 0"):
        hp.VsdOptions(taus=[0.1, 0.0])
    assert not hp.cm_degree_correct(np.eye(3), [0, 0, 60.0], np.eye(3), [0, 0, 0.0])
    assert hp.cm_degree_correct(np.eye(3), [0, 0, 60.0], np.eye(3), [0, 0, 0.0], hp.CmDegreeOptions(max_translation=70))
    with pytest.raises(TypeError, match="has no option 'z_mn'"):
        hp.synth.make_training_batch(mesh, points[:8], CAMERA, z_mn=1.0, **kw)
    with pytest.raises(TypeError, match="options must be a heatpose.DecodeOptions"):
        hp.decode_heatmaps(hp.HeatmapCodec(), np.zeros((1, 64, 64), np.float32), hp.PipelineOptions())


@pytest.mark.parametrize("cls", [hp.CropTransform, hp.CameraModel, hp.Mesh, hp.ObjectModel,
                                 hp.DecodedKeypoints, hp.PnpRansacResult, hp.KeypointPoseResult, hp.PipelineResult,
                                 hp.GateReport, hp.PipelineTimings] + [getattr(hp, name) for name in OPTIONS])
def test_a_bad_state_is_a_value_error(cls):
    for state in [(), (99,), "nonsense", (1, "x")]:
        obj = cls.__new__(cls)
        with pytest.raises(ValueError, match="cannot unpickle"):
            obj.__setstate__(state)


def test_bad_field_values_are_value_errors():
    codec = hp.HeatmapCodec.__new__(hp.HeatmapCodec)
    with pytest.raises(ValueError, match="cannot unpickle.*sigma"):
        codec.__setstate__((1, {"sigma": -1.0}))
    with pytest.raises(ValueError, match="cannot unpickle.*alignment"):
        codec.__setstate__((1, {"alignment": "centre"}))
    crop = hp.CropTransform.__new__(hp.CropTransform)
    with pytest.raises(ValueError, match="cannot unpickle.*width"):
        crop.__setstate__((1, 0.0, 0.0, 1.0, 1.0, "wide", 1))
    with pytest.raises(ValueError, match="cannot unpickle"):
        crop.__setstate__((1, 0.0, 0.0, -1.0, 1.0, 1, 1))
    mesh = hp.Mesh.__new__(hp.Mesh)
    with pytest.raises(ValueError, match="cannot unpickle.*faces"):
        mesh.__setstate__((1, np.zeros((3, 3)), np.zeros((1, 4)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 2))))
    with pytest.raises(ValueError, match="CropTransform: the scales"):
        hp.CropTransform(0, 0, 0.0, 1.0, 10, 10)


# ---- spawn workers: each receives the values pickled, renders targets and decodes them.

def render_and_decode(job):
    codec, mesh, crop, camera, keypoint_ids = job
    keypoints = mesh.vertices[keypoint_ids]
    uv = camera.project(keypoints, R0, T0)
    maps, visibility = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    decoded = hp.decode_heatmaps(codec, maps)
    return maps, visibility, crop.crop_to_image(decoded.xy), decoded


def expected_for(job):
    return render_and_decode(pickle.loads(pickle.dumps(job)))


def jobs(scene):
    codec, mesh, _, _, crop, _ = scene
    camera = hp.CameraModel(K, dist_coeffs=[0.05, -0.02, 0.0, 0.0])
    ids = hp.farthest_point_sampling(mesh.vertices, 8)
    return [(codec, mesh, crop, camera, ids), (codec, mesh, crop, camera, ids[::-1].copy())]


def assert_same_results(got, want):
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g[0], w[0])
        np.testing.assert_array_equal(g[1], w[1])
        np.testing.assert_array_equal(g[2], w[2])
        assert_same_fields(g[3], w[3], DECODED_FIELDS)


def test_a_spawn_pool_renders_and_decodes_in_its_workers(scene):
    work = jobs(scene)
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        got = pool.map(render_and_decode, work)
    want = [render_and_decode(job) for job in work]
    assert_same_results(got, want)
    assert got[0][3].valid.all()


class TargetDataset:
    """A map-style dataset holding heatpose values: pickled to each spawn worker."""

    def __init__(self, work):
        self.work = work

    def __len__(self):
        return len(self.work)

    def __getitem__(self, i):
        maps, visibility, xy, decoded = render_and_decode(self.work[i])
        return maps, visibility, xy, decoded.valid


def test_a_spawn_torch_dataloader_renders_and_decodes_in_its_workers(scene):
    torch = pytest.importorskip("torch")
    work = jobs(scene) * 2
    loader = torch.utils.data.DataLoader(TargetDataset(work), batch_size=None, num_workers=2,
                                         multiprocessing_context="spawn")
    got = list(loader)
    assert len(got) == len(work)
    for (maps, visibility, xy, valid), job in zip(got, work):
        want = render_and_decode(job)
        np.testing.assert_array_equal(maps.numpy(), want[0])
        np.testing.assert_array_equal(visibility.numpy(), want[1])
        np.testing.assert_array_equal(xy.numpy(), want[2])
        np.testing.assert_array_equal(valid.numpy(), want[3].valid)


# ---- torch.multiprocessing spawn (what DDP uses): each process receives a codec, a mesh, an ObjectModel, a
# CameraModel and a PoseEstimate pickled, renders targets, decodes them, estimates the pose and scores it.

def pose_numbers(job):
    codec, mesh, model, camera, crop, reference, keypoint_ids = job
    keypoints = mesh.vertices[keypoint_ids]
    uv = camera.project(keypoints, R0, T0)
    maps, visibility = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    decoded = hp.decode_heatmaps(codec, maps)
    pose = hp.estimate_pose(maps, crop, camera, keypoints, codec=codec)
    return {
        "maps_sum": float(maps.sum(dtype=np.float64)), "visibility": visibility, "xy": decoded.xy,
        "valid": decoded.valid, "success": pose.success, "R": pose.R, "t": pose.t, "covariance": pose.covariance,
        "add": model.add(pose.R, pose.t, R0, T0), "add_reference": model.add(reference.R, reference.t, R0, T0),
        "reference_R": reference.R, "reference_t": reference.t, "reference_used": reference.used,
        "diameter": model.diameter, "threshold": model.threshold(0.1),
    }


def torch_spawned(rank, work, out_dir):
    """torch.multiprocessing.spawn's entry point: fn(rank, *args); the results go back through a file."""
    import os
    with open(os.path.join(out_dir, f"{rank}.pkl"), "wb") as f:
        pickle.dump(pose_numbers(work[rank]), f)


def pose_jobs(scene):
    codec, mesh, keypoints, _, crop, maps = scene
    camera = hp.CameraModel(K, dist_coeffs=[0.05, -0.02, 0.0, 0.0])
    model = hp.ObjectModel(mesh.vertices)
    reference = hp.estimate_pose(maps, crop, CAMERA, keypoints, codec=codec)
    assert reference.success
    ids = hp.farthest_point_sampling(mesh.vertices, 8)
    return [(codec, mesh, model, camera, crop, reference, ids), (codec, mesh, model, camera, crop, reference,
                                                                 ids[::-1].copy())]


def assert_same_numbers(got, want):
    assert got.keys() == want.keys()
    for name in want:
        if isinstance(want[name], np.ndarray):
            np.testing.assert_array_equal(got[name], want[name], err_msg=name)
        else:
            assert got[name] == want[name], name


def test_torch_multiprocessing_spawn_renders_decodes_and_scores(scene, tmp_path):
    mp = pytest.importorskip("torch.multiprocessing")
    work = pose_jobs(scene)
    mp.spawn(torch_spawned, args=(work, str(tmp_path)), nprocs=2, join=True)
    for rank, job in enumerate(work):
        with open(tmp_path / f"{rank}.pkl", "rb") as f:
            got = pickle.load(f)
        want = pose_numbers(job)  # the parent's answer on its own (unpickled) values
        assert_same_numbers(got, want)
        assert got["success"] and got["valid"].all() and got["add"] < 0.01 * got["diameter"]
        assert got["add_reference"] < 0.01 * got["diameter"]


def test_a_torch_spawn_pool_renders_decodes_and_scores(scene):
    mp = pytest.importorskip("torch.multiprocessing")
    work = pose_jobs(scene)
    with mp.get_context("spawn").Pool(2) as pool:
        got = pool.map_async(pose_numbers, work).get(timeout=120)  # a worker that dies fails, not hangs, the test
    for g, job in zip(got, work):
        assert_same_numbers(g, pose_numbers(job))


# ---- views, not silent copies

def test_mesh_arrays_are_read_only_views(scene):
    _, mesh, _, _, _, _ = scene
    mesh = copy.deepcopy(mesh)
    before = mesh.vertices.copy()
    for name in ("vertices", "faces", "normals", "colors", "uvs"):
        array = getattr(mesh, name)
        assert not array.flags.writeable, name
    with pytest.raises(ValueError, match="read-only"):
        mesh.vertices[...] *= 100
    with pytest.raises(ValueError, match="read-only"):
        mesh.faces[0, 0] = 1
    np.testing.assert_array_equal(mesh.vertices, before)
    view = mesh.vertices
    assert np.shares_memory(view, mesh.vertices)  # a view of the storage, not a copy per access
    mesh.vertices = before * 100  # the whole-array setter, in place
    np.testing.assert_array_equal(mesh.vertices, before * 100)
    np.testing.assert_array_equal(view, before * 100)
    with pytest.raises(ValueError, match="vertices"):
        mesh.vertices = before[:10]
    alone = hp.synth.demo_object().vertices  # the view keeps its Mesh alive
    assert alone.shape[1] == 3 and np.isfinite(alone).all()
    model = hp.ObjectModel(before)
    with pytest.raises(ValueError, match="read-only"):
        model.points[0, 0] = 1.0
    camera = hp.CameraModel(K, dist_coeffs=[0.1, 0, 0, 0])
    for array in (camera.camera_matrix, camera.dist_coeffs):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0


# ---- inputs training code has

def test_float64_heatmaps_decode_as_float32(scene):
    codec, _, keypoints, _, crop, maps = scene
    as32 = hp.decode_heatmaps(codec, maps)
    as64 = hp.decode_heatmaps(codec, maps.astype(np.float64))
    assert_same_fields(as64, as32, DECODED_FIELDS)
    strided = np.asfortranarray(maps.astype(np.float64))
    assert_same_fields(hp.decode_heatmaps(codec, strided), as32, DECODED_FIELDS)
    batch = np.stack([maps, maps]).astype(np.float64)
    assert_same_fields(hp.decode_heatmaps(codec, batch, threads=2), hp.decode_heatmaps(codec, np.stack([maps, maps])),
                       DECODED_FIELDS)
    one = hp.estimate_pose(maps.astype(np.float64), crop, CAMERA, keypoints, codec=codec)
    assert_same_fields(one, hp.estimate_pose(maps, crop, CAMERA, keypoints, codec=codec), POSE_FIELDS)
    many = hp.estimate_pose(batch, [crop, crop], CAMERA, keypoints, codec=codec)
    assert len(many) == 2 and all(r.success for r in many)
    np.testing.assert_array_equal(many[0].R, one.R)


def test_tensors_that_require_grad_are_read(scene):
    torch = pytest.importorskip("torch")
    codec, _, keypoints, _, crop, maps = scene
    tensor = torch.from_numpy(maps.copy()).requires_grad_(True)
    decoded = hp.decode_heatmaps(codec, tensor)
    assert_same_fields(decoded, hp.decode_heatmaps(codec, maps), DECODED_FIELDS)
    assert hp._testing.maps_address(tensor) == tensor.data_ptr()  # detached, not copied
    assert tensor.requires_grad and tensor.grad is None
    pose = hp.estimate_pose(tensor, crop, CAMERA, torch.from_numpy(keypoints).requires_grad_(True), codec=codec)
    assert pose.success
    assert_same_fields(hp.decode_heatmaps(codec, tensor.double()), decoded, DECODED_FIELDS)  # float64 tensor too


class FakeCudaTensor:
    """What a CUDA tensor shows heatpose: a device that is not the CPU."""

    class device:
        type = "cuda"

        def __str__(self):
            return "cuda:0"

    device = device()
    is_cuda = True
    requires_grad = False

    def __array__(self, dtype=None):
        raise TypeError("can't convert cuda:0 device type tensor to numpy. Use Tensor.cpu() first.")


def test_a_cuda_tensor_is_told_to_move_to_the_cpu(scene):
    codec, _, keypoints, _, crop, _ = scene
    with pytest.raises(TypeError, match=r"cuda:0.*\.cpu\(\)"):
        hp.decode_heatmaps(codec, FakeCudaTensor())
    with pytest.raises(TypeError, match=r"\.cpu\(\)"):
        hp.estimate_pose(FakeCudaTensor(), crop, CAMERA, keypoints, codec=codec)
    with pytest.raises(TypeError, match=r"points_3d.*\.cpu\(\)"):
        hp.solve_pnp_ransac(FakeCudaTensor(), np.zeros((8, 2)), CAMERA)


# ---- DLPack: CPU tensors in and out without a copy

class DlpackOnly:
    """A producer that offers only the DLPack protocol (as JAX arrays do), not __array__."""

    def __init__(self, tensor):
        self.tensor = tensor

    def __dlpack__(self, stream=None):
        return self.tensor.__dlpack__()

    def __dlpack_device__(self):
        return self.tensor.__dlpack_device__()


def test_dlpack_in_and_out_without_a_copy(scene):
    torch = pytest.importorskip("torch")
    codec, _, keypoints, uv, crop, maps = scene
    rendered, visibility = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    out = torch.utils.dlpack.from_dlpack(rendered)  # heatpose's arrays export through numpy's __dlpack__
    assert out.data_ptr() == rendered.ctypes.data and out.dtype == torch.float32
    np.testing.assert_array_equal(out.numpy(), maps)
    decoded = hp.decode_heatmaps(codec, maps)
    xy = torch.utils.dlpack.from_dlpack(decoded.xy)
    assert xy.data_ptr() == decoded.xy.ctypes.data
    tensor = torch.from_numpy(maps.copy())
    producer = DlpackOnly(tensor)
    assert not hasattr(producer, "__array__")
    assert hp._testing.maps_address(producer) == tensor.data_ptr()  # read in place
    assert_same_fields(hp.decode_heatmaps(codec, producer), decoded, DECODED_FIELDS)
    pose = hp.estimate_pose(producer, crop, CAMERA, keypoints, codec=codec)
    assert pose.success
    # result arrays are read-only views: DLPack cannot mark read-only, so numpy refuses to export them
    with pytest.raises(BufferError):
        pose.R.__dlpack__()
    np.testing.assert_array_equal(torch.from_numpy(pose.R.copy()).numpy(), pose.R)
