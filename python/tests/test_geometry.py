"""Meshes, surface sampling and keypoint selection against numpy/scipy oracles."""
import os

import numpy as np
import pytest
from scipy.spatial import cKDTree

import heatpose as hp


def fps_oracle(points, k, start_index=-1):
    """Greedy FPS transcribed from its definition: cached squared distances to the picked set,
    first index on ties; start_index -1 seeds at the bounding-box centre, which stays in the set."""
    p = np.asarray(points, dtype=np.float64)
    if start_index < 0:
        centre = (p.min(axis=0) + p.max(axis=0)) / 2
        d = ((p - centre) ** 2).sum(axis=1)
        pick = int(np.argmax(d))
    else:
        d = np.full(len(p), np.inf)
        pick = start_index
    picks = []
    for _ in range(k):
        picks.append(pick)
        d = np.minimum(d, ((p - p[pick]) ** 2).sum(axis=1))
        d[picks] = -1
        pick = int(np.argmax(d))
    return np.array(picks)


def curvature_oracle(points, knn):
    _, idx = cKDTree(points).query(points, k=knn)
    out = np.empty(len(points))
    for i, nb in enumerate(idx):
        q = points[nb]
        c = np.cov(q.T, bias=True)
        ev = np.linalg.eigvalsh(c)
        out[i] = max(ev[0], 0) / ev.sum() if ev.sum() > 0 else 0.0
    return out


@pytest.fixture
def cloud():
    return np.random.default_rng(1).normal(size=(3000, 3)) * [30.0, 20.0, 10.0]


@pytest.mark.parametrize("start_index", [-1, 0, 17])
def test_fps_matches_the_definition(cloud, start_index):
    picks = hp.farthest_point_sampling(cloud, 25, start_index=start_index)
    assert picks.dtype == np.int64
    np.testing.assert_array_equal(picks, fps_oracle(cloud, 25, start_index))


def test_fps_float32_is_sampled_in_float_and_distances_decrease(cloud):
    picks, dist = hp.farthest_point_sampling(cloud.astype(np.float32), 20, return_distances=True)
    assert dist.dtype == np.float32
    assert np.all(np.diff(dist[1:]) <= 0)
    assert len(set(picks.tolist())) == 20


def test_fps_prefix_property(cloud):
    np.testing.assert_array_equal(hp.farthest_point_sampling(cloud, 30)[:10], hp.farthest_point_sampling(cloud, 10))


def test_curvature_matches_knn_covariance_eigenvalues(cloud):
    ours = hp.point_curvature(cloud, knn=30)
    np.testing.assert_allclose(ours, curvature_oracle(cloud, 30), rtol=1e-9, atol=1e-12)


def test_curvature_of_a_plane_is_zero():
    rng = np.random.default_rng(2)
    plane = np.c_[rng.uniform(-1, 1, size=(500, 2)), np.zeros(500)]
    assert np.abs(hp.point_curvature(plane, knn=12)).max() < 1e-12


@pytest.mark.parametrize("mode", ["weighted_fps", "top_k", "separated"])
def test_cps_modes_give_distinct_indices(cloud, mode):
    picks = hp.curvature_point_sampling(cloud, 12, mode=mode)
    assert len(set(picks.tolist())) == 12 and picks.min() >= 0 and picks.max() < len(cloud)
    if mode == "top_k":  # the paper's score: curvature x distance to the centroid, the k highest
        score = hp.point_curvature(cloud, knn=30) * np.linalg.norm(cloud - cloud.mean(axis=0), axis=1)
        np.testing.assert_array_equal(np.sort(picks), np.sort(np.argsort(-score, kind="stable")[:12]))


def test_points_are_used_in_place_when_contiguous(cloud):
    assert hp._testing.points_address(cloud) == cloud.ctypes.data
    f32 = cloud.astype(np.float32)
    assert hp._testing.points_address(f32) == f32.ctypes.data
    fortran = np.asfortranarray(cloud)
    assert hp._testing.points_address(fortran) != fortran.ctypes.data  # converted once
    np.testing.assert_array_equal(hp.farthest_point_sampling(fortran, 5), hp.farthest_point_sampling(cloud, 5))


def tetrahedron_mesh():
    v = np.array([[0, 0, 0], [100, 0, 0], [0, 100, 0], [0, 0, 100]], dtype=np.float64)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)
    return hp.Mesh(v, f)


def test_mesh_round_trip_through_ply(tmp_path):
    mesh = tetrahedron_mesh()
    for binary in (True, False):
        path = os.fspath(tmp_path / f"t_{binary}.ply")
        hp.write_ply(path, mesh, binary=binary)
        back = hp.read_mesh(path)
        np.testing.assert_array_equal(back.vertices, mesh.vertices)
        np.testing.assert_array_equal(back.faces, mesh.faces)
        assert back.vertices.shape == (4, 3) and back.faces.dtype == np.int32


def test_surface_samples_lie_on_their_faces():
    mesh = tetrahedron_mesh()
    pts, faces = hp.sample_surface(mesh, 2000, seed=5)
    assert pts.shape == (2000, 3) and faces.shape == (2000,)
    v, f = mesh.vertices, mesh.faces
    for p, fi in zip(pts[:200], faces[:200]):
        a, b, c = v[f[fi]]
        n = np.cross(b - a, c - a)
        assert abs(np.dot(p - a, n)) / np.linalg.norm(n) < 1e-9
    again, _ = hp.sample_surface(mesh, 2000, seed=5)
    np.testing.assert_array_equal(pts, again)
    # Area-uniform: the four faces' areas are 5000, 5000, 5000 and 5000 sqrt(3).
    counts = np.bincount(faces, minlength=4) / 2000
    np.testing.assert_allclose(counts, np.array([1, 1, 1, np.sqrt(3)]) / (3 + np.sqrt(3)), atol=0.04)


def test_diameter_is_the_largest_pairwise_distance(cloud):
    small = cloud[:400]
    brute = np.sqrt(((small[:, None, :] - small[None, :, :]) ** 2).sum(-1)).max()
    assert hp.point_diameter(small) == pytest.approx(brute, rel=1e-12)


def test_bad_input_is_a_clear_error(tmp_path, cloud):
    with pytest.raises(ValueError, match="points"):
        hp.farthest_point_sampling(np.zeros((5, 2)), 2)
    with pytest.raises(ValueError, match="exceeds the number of points"):
        hp.farthest_point_sampling(cloud[:3], 5)
    bad = cloud.copy()
    bad[7, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        hp.point_curvature(bad)
    with pytest.raises(TypeError):
        hp.farthest_point_sampling(np.array([["a", "b", "c"]]), 1)
    with pytest.raises(TypeError):
        hp.farthest_point_sampling(cloud.astype(np.complex128), 1)
    with pytest.raises(ValueError, match="mode"):
        hp.curvature_point_sampling(cloud, 3, mode="fastest")
    with pytest.raises(OSError, match="cannot open"):
        hp.read_mesh(os.fspath(tmp_path / "missing.ply"))
    broken = tmp_path / "broken.ply"
    broken.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n")
    with pytest.raises(ValueError, match="broken.ply"):
        hp.read_mesh(os.fspath(broken))
    with pytest.raises(ValueError, match="faces"):
        hp.Mesh(np.zeros((3, 3)), np.zeros((2, 4)))
