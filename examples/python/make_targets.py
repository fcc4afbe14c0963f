#!/usr/bin/env python3
"""Training targets for a batch of crops, from the same codec the C++ decoder uses.

    python3 examples/python/make_targets.py [--mesh model.ply] [--crops 64] [--keypoints 50] [--out targets.npz]

Picks keypoints on the model with farthest point sampling (PVNet's seed), draws random poses in front of
a LINEMOD camera, crops each object's box as the network will see it, renders one Gaussian target per
keypoint into (N, K, 64, 64) float32 maps, and checks that decoding the targets gives the keypoints back.
Without --mesh, a 80 x 50 x 30 mm box stands in for the model.
"""
import argparse
import sys
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

import heatpose as hp

CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)
Array = npt.NDArray[np.float64]


def box_mesh(size: Tuple[float, float, float] = (80.0, 50.0, 30.0)) -> hp.Mesh:
    sx, sy, sz = (s / 2 for s in size)
    v = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],
         [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return hp.Mesh(v, np.array(f, dtype=np.int32))


def random_rotation(rng: np.random.Generator) -> Array:
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def project(points: Array, R: Array, t: Array) -> Array:
    x = points @ R.T + t
    uv: Array = np.c_[CAMERA[0] * x[:, 0] / x[:, 2] + CAMERA[2], CAMERA[1] * x[:, 1] / x[:, 2] + CAMERA[3]]
    return uv


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mesh", help="PLY or OBJ model (mm); default: a box")
    ap.add_argument("--crops", type=int, default=64)
    ap.add_argument("--keypoints", type=int, default=50)
    ap.add_argument("--sigma", type=float, default=2.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="targets.npz")
    args = ap.parse_args(argv)
    if args.crops < 1 or args.keypoints < 4:
        ap.error("--crops must be >= 1 and --keypoints >= 4")

    mesh = hp.read_mesh(args.mesh) if args.mesh else box_mesh()
    surface, _ = hp.sample_surface(mesh, 20000, seed=args.seed)
    keypoints_3d = surface[hp.farthest_point_sampling(surface, args.keypoints)]
    codec = hp.HeatmapCodec(input_width=256, input_height=256, heatmap_width=64, heatmap_height=64, sigma=args.sigma)

    rng = np.random.default_rng(args.seed)
    boxes: List[Array] = []
    crops: List[Array] = []
    poses: List[Array] = []
    for _ in range(args.crops):
        R = random_rotation(rng)
        t = np.array([rng.uniform(-80, 80), rng.uniform(-60, 60), rng.uniform(600, 1000)])
        uv = project(mesh.vertices, R, t)
        lo, hi = uv.min(axis=0), uv.max(axis=0)
        box = np.r_[lo, hi - lo] + rng.normal(scale=3.0, size=4)  # a detector's jitter
        crop = hp.CropTransform.from_box(box, output_width=256, output_height=256, padding=1.2)
        crops.append(crop.image_to_crop(project(keypoints_3d, R, t)))
        boxes.append(box)
        poses.append(np.c_[R, t])
    keypoints_crop = np.stack(crops)

    start = time.perf_counter()
    maps, visibility = hp.render_heatmaps(codec, keypoints_crop)
    render_ms = 1e3 * (time.perf_counter() - start)
    decoded = hp.decode_heatmaps(codec, maps, threads=0)
    on_map = visibility == 1
    error = np.linalg.norm(decoded.xy - keypoints_crop, axis=-1)[on_map]
    np.savez_compressed(args.out, maps=maps, keypoints_crop=keypoints_crop, visibility=visibility, boxes=np.stack(boxes),
                        poses=np.stack(poses), keypoints_3d=keypoints_3d, camera=np.array(CAMERA),
                        codec=np.array([codec.input_width, codec.input_height, codec.heatmap_width,
                                        codec.heatmap_height, codec.sigma]))
    print(f"rendered {maps.shape} float32 targets in {render_ms:.1f} ms; {on_map.mean():.1%} of keypoints on their map")
    print(f"decode(render(k)) - k: max {error.max():.2e} crop px over the keypoints on the map (DARK)")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
