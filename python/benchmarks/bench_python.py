#!/usr/bin/env python3
"""heatpose from Python beside the usual numpy/scipy code, same inputs, same process; and the
per-call overhead of the bindings against the same C++ calls (issue 29).

    PYTHONPATH=build/python python3 python/benchmarks/bench_python.py [--repeats 7] [--overhead-only]

Prints medians of --repeats runs, the ratio (numpy time / heatpose time: > 1 means heatpose is
faster) and the largest difference between the two results.

Overhead: estimate_pose, decode_heatmaps and render_heatmaps, one detection and a batch of 16 (50
keypoints, 64 x 64 maps, the demo drill), timed from Python and by benchmarks/bench_bindings.cpp (the
release build: cmake --preset release && cmake --build build/release --target bench_bindings) on the
same inputs, which this script writes to a temporary folder (--write-inputs DIR keeps them). Both sides
time loops of at least --min-time s per repetition and take the median of --repeats repetitions, one row
after the other (C++ then Python), so a busy machine affects both alike. Without the program the
section is skipped with a message.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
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


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)  # LINEMOD's


def per_call_time(f, calls, repeats, min_time):
    """Median over `repeats` of the mean time per call in a loop of >= min_time s (Google Benchmark's way)."""
    start = time.perf_counter()
    f()
    n = max(1, int(min_time / max(time.perf_counter() - start, 1e-7)))
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(n):
            f()
        times.append((time.perf_counter() - start) / n)
    return statistics.median(times) / calls


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def overhead_inputs(count=16, keypoints=50, seed=3):
    """16 detections of the demo drill (50 FPS keypoints): boxes, crop keypoints and their rendered
    targets with a network's noise (0.02 of the peak, clipped at 0), float32 (N, K, 64, 64)."""
    rng = np.random.default_rng(seed)
    codec = hp.HeatmapCodec(sigma=2.0)
    mesh = hp.synth.demo_object()
    surface, _ = hp.sample_surface(mesh, 20000, seed=1)
    keypoints_3d = np.ascontiguousarray(surface[hp.farthest_point_sampling(surface, keypoints)])
    boxes, crop_keypoints = [], []
    for _ in range(count):
        R, t = random_rotation(rng), np.array([rng.uniform(-60, 60), rng.uniform(-40, 40), rng.uniform(600, 1000)])
        x = mesh.vertices @ R.T + t
        uv = np.c_[CAMERA[0] * x[:, 0] / x[:, 2] + CAMERA[2], CAMERA[1] * x[:, 1] / x[:, 2] + CAMERA[3]]
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        box = np.r_[lo - 8, hi - lo + 16]
        crop = hp.CropTransform.from_box(box)  # 256 x 256, the codec's input
        x = keypoints_3d @ R.T + t
        kp = np.c_[CAMERA[0] * x[:, 0] / x[:, 2] + CAMERA[2], CAMERA[1] * x[:, 1] / x[:, 2] + CAMERA[3]]
        boxes.append(box)
        crop_keypoints.append(crop.image_to_crop(kp))
    boxes, crop_keypoints = np.array(boxes), np.array(crop_keypoints)
    maps, _ = hp.render_heatmaps(codec, crop_keypoints)
    maps = np.maximum(maps + rng.normal(scale=0.02, size=maps.shape).astype(np.float32), 0).astype(np.float32)
    return codec, keypoints_3d, boxes, crop_keypoints, np.ascontiguousarray(maps)


def write_overhead_inputs(folder, inputs):
    """benchmarks/bench_bindings.cpp's input format (its header comment): text with every number as repr."""
    codec, keypoints_3d, boxes, crop_keypoints, maps = inputs
    os.makedirs(folder, exist_ok=True)
    lines = ["heatpose-bench-bindings 1",
             f"codec {codec.input_width} {codec.input_height} {codec.heatmap_width} {codec.heatmap_height} "
             f"{codec.sigma!r} {codec.truncation!r} {codec.alignment}",
             "camera " + " ".join(repr(float(c)) for c in CAMERA),
             f"sizes {maps.shape[0]} {maps.shape[1]}", "keypoints_3d"]
    lines += [" ".join(repr(float(v)) for v in row) for row in keypoints_3d]
    lines.append("boxes")
    lines += [" ".join(repr(float(v)) for v in row) for row in boxes]
    lines.append("keypoints_crop")
    lines += [" ".join(repr(float(v)) for v in row) for row in crop_keypoints.reshape(-1, 2)]
    lines.append("maps maps.f32")
    with open(os.path.join(folder, "inputs.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    maps.astype("<f4").tofile(os.path.join(folder, "maps.f32"))


def cpp_per_call_us(program, folder, name, calls, repeats, min_time):
    """The median of bench_bindings' repetitions for one benchmark, us per call."""
    run = subprocess.run([program, f"--inputs={folder}", f"--benchmark_filter=^{name}$",
                          f"--benchmark_repetitions={repeats}", "--benchmark_report_aggregates_only=true",
                          "--benchmark_format=json", f"--benchmark_min_time={min_time}"],
                         capture_output=True, text=True, check=True)
    rows = json.loads(run.stdout)["benchmarks"]
    for row in rows:
        if row.get("aggregate_name") == "median" or (repeats == 1 and row.get("run_type") == "iteration"):
            if row.get("error_occurred"):
                raise RuntimeError(f"{name}: {row.get('error_message')}")
            assert row["time_unit"] == "us", row
            return row["real_time"] / calls
    raise RuntimeError(f"{name}: no median in {run.stdout[:200]}")


def cpp_total_us(result):
    """The C++ pipeline's own timer of one estimate_pose (PipelineResult.timings.total_us)."""
    return result.timings.total_us


def overhead(args):
    """The per-call overhead table of estimate_pose, decode_heatmaps and render_heatmaps."""
    program = args.bindings_bench
    if not os.access(program, os.X_OK):
        print(f"\n(per-call overhead skipped: no {program}; cmake --preset release && "
              "cmake --build build/release --target bench_bindings)")
        return
    inputs = overhead_inputs()
    codec, keypoints_3d, boxes, crop_keypoints, maps = inputs
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.write_inputs or tmp
        write_overhead_inputs(folder, inputs)
        one_maps, one_box, one_kp = maps[0], boxes[0], crop_keypoints[0]
        out1, out16 = np.empty_like(maps[0]), np.empty_like(maps)
        # The C++ pipeline's timer inside each Python estimate_pose, for the cross-check column.
        one = hp.estimate_pose(one_maps, one_box, CAMERA, keypoints_3d, codec=codec)
        many = hp.estimate_pose(maps, boxes, CAMERA, keypoints_3d, codec=codec)
        assert one.success and all(r.success for r in many), "estimate_pose failed on the benchmark's inputs"
        inner = {"estimate_pose/1": statistics.median(
                     cpp_total_us(hp.estimate_pose(one_maps, one_box, CAMERA, keypoints_3d, codec=codec))
                     for _ in range(args.repeats * 20)),
                 "estimate_pose/16": statistics.median(
                     sum(cpp_total_us(r) for r in hp.estimate_pose(maps, boxes, CAMERA, keypoints_3d, codec=codec))
                     for _ in range(args.repeats * 4)) / 16}
        calls = [
            ("estimate_pose/1", 1, lambda: hp.estimate_pose(one_maps, one_box, CAMERA, keypoints_3d, codec=codec)),
            ("estimate_pose/16", 16, lambda: hp.estimate_pose(maps, boxes, CAMERA, keypoints_3d, codec=codec)),
            ("decode_heatmaps/1", 1, lambda: hp.decode_heatmaps(codec, one_maps)),
            ("decode_heatmaps/16", 16, lambda: hp.decode_heatmaps(codec, maps)),
            ("render_heatmaps/1", 1, lambda: hp.render_heatmaps(codec, one_kp, out=out1)),
            ("render_heatmaps/16", 16, lambda: hp.render_heatmaps(codec, crop_keypoints, out=out16)),
        ]
        rows = []
        for name, n, f in calls:
            # Interleaved pairs (one C++ repetition, then one Python repetition), so that the VM's slow
            # phases, which last seconds, hit both sides of a pair: the ratio and the overhead are the
            # medians over the pairs, the times the medians of each side.
            pairs = [(cpp_per_call_us(program, folder, name, n, 1, args.min_time),
                      1e6 * per_call_time(f, n, 1, args.min_time)) for _ in range(args.repeats)]
            rows.append((name, n, statistics.median(c for c, _ in pairs), statistics.median(p for _, p in pairs),
                         statistics.median(p - c for c, p in pairs), statistics.median(p / c for c, p in pairs)))
    print(f"\nPer-call overhead of the bindings (medians of {args.repeats} interleaved C++/Python pairs; {maps.shape[1]} keypoints, "
          f"{maps.shape[2]}x{maps.shape[3]} float32 maps; per detection for the batches of 16)\n")
    print("| call | C++ | Python | overhead (Python - C++) | Python / C++ | C++ inside the Python call | goal |")
    print("|---|---|---|---|---|---|---|")
    for name, n, cpp, py, over, ratio in rows:
        met = over * n <= 5.0 or (n == 16 and ratio <= 1.2)
        goal = ("met" if met else "not met") + (" (<= 5 us per call)" if n == 1 else " (<= 1.2x or <= 5 us per call)")
        check = f"{inner[name]:.1f} us" if name in inner else "-"
        fn, size = name.split("/")
        label = f"`{fn}`, " + ("1 detection" if n == 1 else "batch of 16, per detection")
        print(f"| {label} | {cpp:.2f} us | {py:.2f} us | {over:+.2f} us{f' ({over * n:+.1f} us per call)' if n > 1 else ''}"
              f" | {ratio:.3f}x | {check} | {goal} |")
    if args.write_inputs:
        print(f"\ninputs kept in {os.path.abspath(args.write_inputs)}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--overhead-only", action="store_true", help="only the per-call overhead table")
    ap.add_argument("--min-time", type=float, default=0.2, help="seconds per repetition in the overhead table")
    ap.add_argument("--bindings-bench", default=os.path.join(ROOT, "build", "release", "benchmarks", "bench_bindings"),
                    help="the C++ program of the overhead table (default: the release build's)")
    ap.add_argument("--write-inputs", metavar="DIR", help="write the overhead table's inputs to DIR (and keep them)")
    args = ap.parse_args()
    if args.overhead_only:
        overhead(args)
        return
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
    overhead(args)


if __name__ == "__main__":
    main()
