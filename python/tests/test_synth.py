"""heatpose.synth (rendered training samples) and focal_heatmap_loss: checked against
independent projections, a numpy transcription of the loss and the training script's torch
loss."""
import importlib.util
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import heatpose as hp

CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def keypoints_of(mesh, k=8):
    surface, _ = hp.sample_surface(mesh, 5000, seed=1)
    return surface[hp.farthest_point_sampling(surface, k)]


def test_batches_project_the_keypoints_and_do_not_depend_on_the_split():
    mesh = hp.synth.demo_object()
    kp = keypoints_of(mesh)
    b = hp.synth.make_training_batch(mesh, kp, CAMERA, input_width=96, input_height=96, count=4, seed=3)
    assert b["images"].shape == (4, 96, 96, 3) and b["images"].dtype == np.uint8
    assert b["keypoints_crop"].shape == (4, 8, 2)
    first = hp.synth.make_training_batch(mesh, kp, CAMERA, input_width=96, input_height=96, first_index=0, count=2, seed=3)
    second = hp.synth.make_training_batch(mesh, kp, CAMERA, input_width=96, input_height=96, first_index=2, count=2, seed=3)
    for key in b:
        np.testing.assert_array_equal(b[key], np.concatenate([first[key], second[key]]))
    other = hp.synth.make_training_batch(mesh, kp, CAMERA, input_width=96, input_height=96, count=4, seed=4)
    assert not np.array_equal(other["images"], b["images"])
    fx, fy, cx, cy = CAMERA
    for i in range(4):
        R, t = b["R"][i], b["t"][i]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        x = kp @ R.T + t
        uv = np.c_[fx * x[:, 0] / x[:, 2] + cx, fy * x[:, 1] / x[:, 2] + cy]
        crop = hp.CropTransform.from_box(b["boxes"][i], output_width=96, output_height=96, padding=1.15)
        np.testing.assert_allclose(crop.image_to_crop(uv), b["keypoints_crop"][i], atol=1e-9)
        # The box holds the whole model's projection (before its jitter of <= 10%).
        v = mesh.vertices @ R.T + t
        u = fx * v[:, 0] / v[:, 2] + cx
        x0, y0, w, h = b["boxes"][i]
        assert x0 - 0.2 * w < u.min() and u.max() < x0 + 1.2 * w


def test_canonical_pose_of_the_can():
    can = hp.synth.cylinder(50.0, 120.0, 48, 6)
    kp = keypoints_of(can)
    plain = hp.synth.make_training_batch(can, kp, CAMERA, count=6, seed=8)
    canon = hp.synth.make_training_batch(can, kp, CAMERA, count=6, seed=8, canonical_z_symmetry=True)
    np.testing.assert_array_equal(plain["images"], canon["images"])
    for i in range(6):
        S = plain["R"][i].T @ canon["R"][i]  # a turn about z, possibly after a half turn about x
        assert abs(abs(S[2, 2]) - 1) < 1e-9
        camera_obj = -canon["R"][i].T @ canon["t"][i]
        assert abs(camera_obj[1]) < 1e-6 * np.linalg.norm(camera_obj) and camera_obj[0] >= 0 and camera_obj[2] >= 0


def test_bad_input():
    mesh = hp.synth.demo_object()
    kp = keypoints_of(mesh)
    with pytest.raises(ValueError, match="count"):
        hp.synth.make_training_batch(mesh, kp, CAMERA, count=0)
    bad = kp.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="keypoints_3d"):
        hp.synth.make_training_batch(mesh, bad, CAMERA, count=1)
    with pytest.raises(ValueError, match="input_width"):
        hp.synth.make_training_batch(mesh, kp, CAMERA, input_width=4, count=1)
    with pytest.raises(ValueError, match="radius"):
        hp.synth.cylinder(-1.0, 10.0)


def focal_numpy(p, y, alpha=2.0, beta=4.0, clamp=1e-4):
    """CenterNet's eq. 1 written out independently (float64)."""
    p = np.clip(p.astype(np.float64), clamp, 1 - clamp)
    y = y.astype(np.float64)
    pos = y == 1
    positive = np.sum((1 - p[pos]) ** alpha * np.log(p[pos]))
    negative = np.sum((1 - y[~pos]) ** beta * p[~pos] ** alpha * np.log(1 - p[~pos]))
    return -negative if pos.sum() == 0 else -(positive + negative) / pos.sum()


def test_focal_loss_against_numpy_and_the_training_script():
    codec = hp.HeatmapCodec(input_width=128, input_height=128, heatmap_width=32, heatmap_height=32, sigma=1.5)
    rng = np.random.default_rng(0)
    targets, _ = hp.render_heatmaps(codec, rng.uniform(0, 127, (2, 5, 2)), peak_on_pixel=True)
    assert (targets == 1).sum() == 10
    pred = rng.uniform(0, 1, targets.shape).astype(np.float32)
    assert hp.focal_heatmap_loss(pred, targets) == pytest.approx(focal_numpy(pred, targets), rel=1e-9)
    no_positive = targets * 0.5
    assert hp.focal_heatmap_loss(pred, no_positive) == pytest.approx(focal_numpy(pred, no_positive), rel=1e-9)
    with pytest.raises(ValueError):
        hp.focal_heatmap_loss(pred, targets[:1])
    if importlib.util.find_spec("torch") is None:
        pytest.skip("python3-torch is not installed")
    import sys
    import torch
    sys.path.insert(0, os.path.join(ROOT, "examples", "train"))
    from heatnet_small import focal_loss
    torch_loss = float(focal_loss(torch.from_numpy(pred).double(), torch.from_numpy(targets).double()))
    assert torch_loss == pytest.approx(hp.focal_heatmap_loss(pred, targets), rel=1e-6)


def test_the_training_scripts_quality_focal_loss_is_gfls_and_fits_soft_targets():
    """examples/train's quality focal loss against Li et al.'s formula written in numpy, and
    the property the sub-pixel triples rely on: for a soft target t, the loss is smallest at p = t."""
    if importlib.util.find_spec("torch") is None:
        pytest.skip("python3-torch is not installed")
    import sys
    import torch
    sys.path.insert(0, os.path.join(ROOT, "examples", "train"))
    from heatnet_small import quality_focal_sum

    rng = np.random.default_rng(5)
    codec = hp.HeatmapCodec(input_width=64, input_height=64, heatmap_width=16, heatmap_height=16, sigma=1.5)
    targets, _ = hp.render_heatmaps(codec, rng.uniform(5, 58, size=(4, 2)))
    pred = rng.uniform(0.01, 0.99, targets.shape)
    t = targets.astype(np.float64)
    oracle = (np.abs(t - pred) ** 2 * -(t * np.log(pred) + (1 - t) * np.log(1 - pred))).sum()
    value = float(quality_focal_sum(torch.from_numpy(pred), torch.from_numpy(t)))
    assert value == pytest.approx(oracle, rel=1e-9)
    for target in (0.0, 0.3, 0.8):  # minimum over a grid of p at p = t (clamped away from 0)
        ps = np.linspace(1e-3, 1 - 1e-3, 999)
        losses = [float(quality_focal_sum(torch.tensor([p]), torch.tensor([target]))) for p in ps]
        assert abs(ps[int(np.argmin(losses))] - max(target, 1e-3)) < 2e-3


def test_train_records_the_decoding_and_refuses_a_mismatched_one(tmp_path):
    """examples/train/train.py end to end at the smallest size (one step of two crops): the
    manifest records --decoding and the Python check's decoder; a decoder the triple's targets
    do not match (DARK on peak-on-pixel targets) is refused before training."""
    if importlib.util.find_spec("torch") is None:
        pytest.skip("python3-torch is not installed")
    script = os.path.join(ROOT, "examples", "train", "train.py")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    refused = subprocess.run([sys.executable, script, "--out", str(tmp_path / "dark"), "--decoding", "dark"],
                             capture_output=True, text=True, env=env)
    assert refused.returncode == 2 and "takes the cut for an offset" in refused.stderr, refused.stderr
    assert not (tmp_path / "dark").exists()
    out = tmp_path / "tiny"
    run = subprocess.run([sys.executable, script, "--out", str(out), "--steps", "1", "--batch", "2", "--eval-frames",
                          "1", "--widths", "4", "4", "4", "4", "--head", "4", "--threads", "1", "--decoding",
                          "gaussian_fit"], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    manifest = json.load(open(out / "manifest.json"))
    assert manifest["codec"]["target"]["peak_on_pixel"] is True
    assert manifest["codec"]["decoding"]["refinement"] == "gaussian_fit"
    assert "GaussianFit reads that centre" in manifest["codec"]["decoding"]["why"]
    assert manifest["training"]["python_check_decoding"] == "gaussian_fit"
    assert manifest["network"]["widths"] == [4, 4, 4, 4] and manifest["network"]["head"] == 4
