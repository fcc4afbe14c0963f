"""Pose errors from Python against numpy/scipy transcriptions of their definitions."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

import heatpose as hp

from test_pose import CAMERA, project, rotation


@pytest.fixture
def model():
    rng = np.random.default_rng(21)
    points = rng.normal(size=(5000, 3)) * [40.0, 25.0, 15.0]
    R_gt, t_gt = rotation(rng), np.array([5.0, 10.0, 800.0])
    angle = np.deg2rad(7.0)
    small = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    R_est = small @ R_gt
    t_est = t_gt + [3.0, -2.0, 12.0]
    return points, R_est, t_est, R_gt, t_gt


def test_add_is_the_mean_point_distance(model):
    points, R_est, t_est, R_gt, t_gt = model
    oracle = np.linalg.norm(points @ R_est.T + t_est - (points @ R_gt.T + t_gt), axis=1).mean()
    assert hp.add_error(points, R_est, t_est, R_gt, t_gt) == pytest.approx(oracle, rel=1e-12)


def test_adds_is_the_mean_closest_point_distance(model):
    points, R_est, t_est, R_gt, t_gt = model
    est = points @ R_est.T + t_est
    gt = points @ R_gt.T + t_gt
    oracle = cKDTree(est).query(gt)[0].mean()
    assert hp.adds_error(points, R_est, t_est, R_gt, t_gt) == pytest.approx(oracle, rel=1e-12)
    m = hp.ObjectModel(points, symmetric=True)
    assert m.adds(R_est, t_est, R_gt, t_gt) == pytest.approx(oracle, rel=1e-12)
    assert m.add_or_adds(R_est, t_est, R_gt, t_gt) == m.adds(R_est, t_est, R_gt, t_gt)
    assert hp.ObjectModel(points).add_or_adds(R_est, t_est, R_gt, t_gt) == m.add(R_est, t_est, R_gt, t_gt)


def test_object_model_diameter_and_threshold(model):
    points = model[0][:600]
    brute = np.sqrt(((points[:, None] - points[None]) ** 2).sum(-1)).max()
    m = hp.ObjectModel(points)
    assert m.diameter == pytest.approx(brute, rel=1e-12) and m.size == 600
    assert m.threshold() == pytest.approx(0.1 * brute)
    assert hp.ObjectModel(points, diameter=123.0).threshold(0.5) == 61.5


def test_mssd_and_mspd_with_symmetries(model):
    points, R_est, t_est, R_gt, t_gt = model
    est = points @ R_est.T + t_est
    flip = np.eye(4)
    flip[:3, :3] = np.diag([-1.0, -1.0, 1.0])  # 180 degrees about z
    symmetries = np.stack([np.eye(4), flip])
    per_sym = []
    per_sym_px = []
    for S in symmetries:
        gt = (points @ S[:3, :3].T + S[:3, 3]) @ R_gt.T + t_gt
        per_sym.append(np.linalg.norm(est - gt, axis=1).max())
        sym_R = R_gt @ S[:3, :3]
        sym_t = R_gt @ S[:3, 3] + t_gt
        per_sym_px.append(np.linalg.norm(project(points, R_est, t_est) - project(points, sym_R, sym_t), axis=1).max())
    assert hp.mssd_error(points, R_est, t_est, R_gt, t_gt) == pytest.approx(per_sym[0], rel=1e-12)
    assert hp.mssd_error(points, R_est, t_est, R_gt, t_gt, symmetries) == pytest.approx(min(per_sym), rel=1e-12)
    assert hp.mspd_error(points, R_est, t_est, R_gt, t_gt, CAMERA, symmetries) == pytest.approx(min(per_sym_px), rel=1e-9)


def test_bop_thresholds_and_results_csv(tmp_path):
    np.testing.assert_allclose(hp.bop_mssd_thresholds(200.0), np.arange(0.05, 0.51, 0.05) * 200.0, rtol=1e-15)
    np.testing.assert_allclose(hp.bop_mspd_thresholds(640.0), np.arange(5, 51, 5) * 640 / 640, rtol=1e-15)
    csv = tmp_path / "results.csv"
    csv.write_text(
        "scene_id,im_id,obj_id,score,R,t,time\n"
        "1,3,5,0.9,1 0 0 0 1 0 0 0 1,10 20 800,0.12\n"
        "2,4,6,0.5,0 -1 0 1 0 0 0 0 1,-5 0 900,-1\n"
    )
    r = hp.read_bop_results_csv(str(csv))
    np.testing.assert_array_equal(r["scene_id"], [1, 2])
    np.testing.assert_array_equal(r["obj_id"], [5, 6])
    np.testing.assert_array_equal(r["R"][1], [[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    np.testing.assert_array_equal(r["t"][0], [10, 20, 800])
    assert r["time"][1] == -1
    csv.write_text("scene_id,im_id,obj_id,score,R,t,time\n1,3,5,0.9,1 0 0,10 20 800,0.12\n")
    with pytest.raises(ValueError, match="results.csv"):
        hp.read_bop_results_csv(str(csv))


def test_metric_input_errors(model):
    points, R_est, t_est, R_gt, t_gt = model
    with pytest.raises(ValueError, match="rotation"):
        hp.add_error(points, np.eye(2), t_est, R_gt, t_gt)
    with pytest.raises(ValueError, match="translation"):
        hp.add_error(points, R_est, [1, 2], R_gt, t_gt)
    bad = R_est.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError):
        hp.adds_error(points, bad, t_est, R_gt, t_gt)
    with pytest.raises(ValueError):
        hp.add_error(np.zeros((0, 3)), R_est, t_est, R_gt, t_gt)
    with pytest.raises(ValueError, match="symmetries"):
        hp.mssd_error(points, R_est, t_est, R_gt, t_gt, np.eye(4))
    with pytest.raises(hp.PoseError, match="coincide"):
        hp.ObjectModel(np.zeros((10, 3)))  # degenerate: all points coincide and no diameter given
