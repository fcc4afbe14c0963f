#!/usr/bin/env python3
"""heatpose from Python beside the usual numpy/scipy code, same inputs, same process.

    PYTHONPATH=build/python python3 python/benchmarks/bench_python.py [--repeats 7]

Prints medians of --repeats runs, the ratio (numpy time / heatpose time: > 1 means heatpose is
faster) and the largest difference between the two results.
"""
import argparse
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.spatial import cKDTree

import heatpose as hp


def median_time(f, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def rotation(angle_deg, axis):
    a = np.deg2rad(angle_deg)
    c, s = np.cos(a), np.sin(a)
    x, y, z = np.asarray(axis) / np.linalg.norm(axis)
    return np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                     [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                     [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])


def numpy_gaussians(codec, keypoints):
    """The vectorised numpy target renderer most training code uses (full maps, no window)."""
    s = codec.input_width / codec.heatmap_width
    c = (keypoints + 0.5) / s - 0.5
    xs = np.arange(codec.heatmap_width, dtype=np.float32)
    ys = np.arange(codec.heatmap_height, dtype=np.float32)
    gx = np.exp(-((xs - c[..., 0:1].astype(np.float32)) ** 2) / np.float32(2 * codec.sigma**2))
    gy = np.exp(-((ys - c[..., 1:2].astype(np.float32)) ** 2) / np.float32(2 * codec.sigma**2))
    return gy[..., :, None] * gx[..., None, :]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    rows = []

    # ADD-S on a 40k-point model, per pose: a solid cloud (the estimate 3 deg / 6.7 mm off), and
    # a surface, as CAD vertices are (an ellipsoid shell; the estimate 6 deg / 9 mm off, so
    # most true points lie a few millimetres off the estimated surface).
    cloud = rng.normal(size=(40000, 3)) * [40.0, 25.0, 15.0]
    directions = rng.normal(size=(40000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    shell = directions * (1.0 + 0.01 * rng.normal(size=(40000, 1))) * [60.0, 40.0, 30.0]
    R_gt, t_gt = rotation(30, [1, 2, 3]), np.array([10.0, -5.0, 800.0])
    for name, points, R_est, t_est in (
        ("40k points", cloud, rotation(33, [1, 2, 3.2]), t_gt + [2.0, 1.0, 6.0]),
        ("40k-point surface", shell, rotation(36, [1, 2, 3.3]), t_gt + [5.0, -4.0, 6.0]),
    ):
        def scipy_adds():
            est = points @ R_est.T + t_est
            return cKDTree(est).query(points @ R_gt.T + t_gt)[0].mean()

        t_scipy, ref = median_time(scipy_adds, args.repeats)
        t_ours, ours = median_time(lambda: hp.adds_error(points, R_est, t_est, R_gt, t_gt), args.repeats)
        rows.append((f"adds_error, {name}, per pose (cKDTree per pose)", t_ours, t_scipy, abs(ours - ref)))
        model = hp.ObjectModel(points)
        t_model, ours = median_time(lambda: model.adds(R_est, t_est, R_gt, t_gt), args.repeats)
        rows.append((f"ObjectModel.adds, {name}, per pose (index kept)", t_model, t_scipy, abs(ours - ref)))

    # Training targets: 64 crops x 50 keypoints x 64 x 64.
    codec = hp.HeatmapCodec(sigma=2.0)
    keypoints = rng.uniform(0, 255, size=(64, 50, 2))
    out = np.empty((64, 50, 64, 64), dtype=np.float32)
    t_np, ref_maps = median_time(lambda: numpy_gaussians(codec, keypoints), args.repeats)
    t_render, (maps, _) = median_time(lambda: hp.render_heatmaps(codec, keypoints, out=out), args.repeats)
    # heatpose truncates at 3 sigma (zero beyond); the numpy maps are full, so compare inside the window.
    inside = maps > 0
    rows.append(("render_heatmaps 64x50x64x64 into an array (numpy Gaussians)", t_render, t_np,
                 float(np.abs(maps - ref_maps)[inside].max())))

    # Import time of a fresh interpreter.
    t_import = min(float(subprocess.run([sys.executable, "-c", "import time; s = time.perf_counter(); import heatpose; "
                                         "print(time.perf_counter() - s)"], capture_output=True, text=True,
                                        check=True).stdout) for _ in range(3))

    print("| what | heatpose | numpy/scipy | speed-up | max difference |")
    print("|---|---|---|---|---|")
    for name, ours_t, theirs_t, diff in rows:
        print(f"| {name} | {1e3 * ours_t:.2f} ms | {1e3 * theirs_t:.2f} ms | {theirs_t / ours_t:.1f}x | {diff:.1e} |")
    print(f"\nimport heatpose: {1e3 * t_import:.0f} ms (best of 3 fresh interpreters)")


if __name__ == "__main__":
    main()
