#!/usr/bin/env python3
"""A PyTorch training loop on heatpose, written the way PyTorch users write one.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_loop.py [--steps 300] [--batch-size 16]
        [--crop 64] [--workers 2] [--val-frames 64]

- A map-style torch Dataset whose __getitem__ renders sample i (heatpose.synth.make_training_batch:
  a random pose of the demo drill, a detector's jittered box, its crop) and the crop's heatmap
  targets (heatpose.render_heatmaps with the codec the decoder uses).
- DataLoader(num_workers=2, multiprocessing_context="spawn"), as DDP, Lightning, macOS and Windows
  start workers: the dataset (a Mesh, a CameraModel, a HeatmapCodec, numpy arrays) is pickled
  to each worker.
- A few Adam steps of a tiny fully convolutional network (stride 4, K heatmaps), MSE on the maps.
- Validation on held-out samples (another seed, the same spawn loader): the network's maps go
  through heatpose.estimate_pose (decode, weighted RANSAC PnP, refinement, validity gate) with each
  sample's crop, and the poses are scored with ADD through heatpose.ObjectModel; the target maps
  go through the same path as a check of the wiring (their ADD accuracy is ~1).

A short run does not learn the task (the ADD accuracy stays near 0): the point is the loop.
"""
from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from typing import Dict, List, Optional, Sequence

import numpy as np
import numpy.typing as npt
import torch
from torch import nn
from torch.utils.data import DataLoader, Dataset

import heatpose as hp

# LINEMOD's camera, the one heatpose.synth renders with by default.
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
CROP_PADDING = 1.15  # the crop around the box, as synth.make_training_batch cuts it (TrainingSampleOptions)
STRIDE = 4  # crop px per heatmap px
MEAN, STD = 0.5, 0.25  # network input = (rgb / 255 - MEAN) / STD

Sample = Dict[str, torch.Tensor]


def crop_of(box: npt.NDArray[np.float64], size: int) -> List[float]:
    """(left, top, scale_x, scale_y) of the size x size crop synth.make_training_batch cut around `box`
    (x, y, w, h, image px): a square of CROP_PADDING x the box's longer side about its centre
    (CropTransform::from_box's rule); hp.CropTransform(*crop_of(box, size), size, size) is that crop."""
    x, y, w, h = (float(v) for v in box)
    side = max(w, h) * CROP_PADDING
    return [x + w / 2 - side / 2, y + h / 2 - side / 2, size / side, size / side]


class RenderedCrops(Dataset[Sample]):
    """Sample i of the stream `seed`: a rendered crop and its targets; depends only on (seed, i).

    Holds heatpose values (Mesh, CameraModel, HeatmapCodec), which pickle, so the dataset travels
    to spawn workers as any other picklable dataset does."""

    def __init__(self, mesh: hp.Mesh, keypoints_3d: npt.NDArray[np.float64], camera: hp.CameraModel,
                 codec: hp.HeatmapCodec, length: int, seed: int) -> None:
        self.mesh = mesh
        self.keypoints_3d = keypoints_3d
        self.camera = camera
        self.codec = codec
        self.length = length
        self.seed = seed

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, index: int) -> Sample:
        if not 0 <= index < self.length:
            raise IndexError(index)
        c = self.codec
        # mesh, keypoints, camera, input width, input height, first index, count, seed
        b = hp.synth.make_training_batch(self.mesh, self.keypoints_3d, self.camera, c.input_width, c.input_height,
                                         index, 1, self.seed)
        keypoints_crop = b["keypoints_crop"][0].astype(np.float64)
        maps, visibility = hp.render_heatmaps(c, keypoints_crop)  # (K, H/4, W/4) float32, (K,)
        image = torch.from_numpy(b["images"][0]).permute(2, 0, 1).float()
        return {
            "image": (image / 255.0 - MEAN) / STD,  # (3, H, W)
            "target": torch.from_numpy(maps),
            "visibility": torch.from_numpy(visibility),
            "keypoints_crop": torch.from_numpy(keypoints_crop),
            "crop": torch.tensor(crop_of(b["boxes"][0].astype(np.float64), c.input_width), dtype=torch.float64),
            "R": torch.from_numpy(b["R"][0].astype(np.float64)),
            "t": torch.from_numpy(b["t"][0].astype(np.float64)),
        }


def conv(cin: int, cout: int, stride: int = 1, dilation: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, dilation, dilation, bias=False), nn.BatchNorm2d(cout),
                         nn.ReLU(inplace=True))


class TinyHeatNet(nn.Module):
    """(N, 3, S, S) -> (N, K, S/4, S/4): two stride-2 3x3 convolutions, two dilated ones at stride 4
    (a 55 px receptive field: the whole object in a 64 px crop), a 1x1 head."""

    def __init__(self, keypoints: int, width: int = 32) -> None:
        super().__init__()
        self.body = nn.Sequential(conv(3, width // 2, stride=2), conv(width // 2, width, stride=2),
                                  conv(width, width, dilation=2), conv(width, width, dilation=4))
        self.head = nn.Conv2d(width, keypoints, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        maps: torch.Tensor = self.head(self.body(x))
        return maps


def loader(dataset: RenderedCrops, batch_size: int, workers: int, shuffle: bool) -> DataLoader[Sample]:
    """The DataLoader a PyTorch user writes; spawn workers (no fork) when there are workers."""
    return DataLoader(dataset, batch_size=batch_size, shuffle=shuffle, num_workers=workers,
                      multiprocessing_context="spawn" if workers > 0 else None,
                      generator=torch.Generator().manual_seed(0) if shuffle else None)


def estimate_poses(maps: torch.Tensor, crop_params: torch.Tensor, camera: hp.CameraModel,
                   keypoints_3d: npt.NDArray[np.float64], codec: hp.HeatmapCodec) -> List[hp.PipelineResult]:
    """One pose per detection: a batch of (N, K, h, w) maps with each detection's crop."""
    crops = []
    for left, top, scale_x, scale_y in crop_params.tolist():
        crops.append(hp.CropTransform(left, top, scale_x, scale_y, codec.input_width, codec.input_height))
    poses = hp.estimate_pose(maps.detach().cpu().contiguous(), crops, camera, keypoints_3d, codec=codec)
    assert isinstance(poses, list) and len(poses) == len(crops)  # a batch gives a list, one per detection
    return poses


class Score:
    """ADD accuracy (ADD < fraction x the diameter) and the ADD of the poses found."""

    def __init__(self, model: hp.ObjectModel, fraction: float = 0.1) -> None:
        self.model = model
        self.threshold = model.threshold(fraction)
        self.frames = 0
        self.found = 0
        self.correct = 0
        self.add_mm: List[float] = []

    def add(self, poses: Sequence[hp.PipelineResult], R_gt: torch.Tensor, t_gt: torch.Tensor) -> None:
        for pose, R, t in zip(poses, R_gt.numpy(), t_gt.numpy()):
            self.frames += 1
            if not pose.success:
                continue
            error = self.model.add(pose.R, pose.t, R, t)
            self.found += 1
            self.add_mm.append(error)
            self.correct += error < self.threshold

    @property
    def accuracy(self) -> float:
        return self.correct / self.frames if self.frames else 0.0

    def summary(self) -> str:
        median = f"{statistics.median(self.add_mm):.2f} mm" if self.add_mm else "n/a"
        return (f"{self.accuracy:.3f} ({self.correct}/{self.frames} frames; {self.found} poses passed the gate, "
                f"median ADD {median}; threshold {self.threshold:.1f} mm)")


def train(model: TinyHeatNet, data: DataLoader[Sample], steps: int, lr: float) -> List[float]:
    optimiser = torch.optim.Adam(model.parameters(), lr=lr)
    losses: List[float] = []
    model.train()
    start = time.perf_counter()
    while len(losses) < steps:
        batch: Sample
        for batch in data:
            prediction = model(batch["image"])
            loss = nn.functional.mse_loss(prediction, batch["target"], reduction="sum") / len(prediction)
            optimiser.zero_grad()
            torch.autograd.backward(loss)  # loss.backward(), which torch 1.13 leaves unannotated (mypy --strict)
            optimiser.step()
            losses.append(float(loss))
            if len(losses) % max(1, steps // 5) == 0 or len(losses) == steps:
                print(f"step {len(losses):4d}  loss {losses[-1]:.3f}  ({time.perf_counter() - start:.1f} s)", flush=True)
            if len(losses) == steps:
                break
    return losses


def validate(model: TinyHeatNet, data: DataLoader[Sample], camera: hp.CameraModel,
             keypoints_3d: npt.NDArray[np.float64], codec: hp.HeatmapCodec, scorer: hp.ObjectModel) -> Dict[str, Score]:
    """The network's maps and the targets through estimate_pose, scored with ADD; also the
    decoded keypoints' error in crop px (hp.decode_heatmaps)."""
    scores = {"network": Score(scorer), "targets": Score(scorer)}
    pixel_errors: List[float] = []
    model.eval()
    with torch.no_grad():
        batch: Sample
        for batch in data:
            maps = model(batch["image"])
            for name, m in (("network", maps), ("targets", batch["target"])):
                scores[name].add(estimate_poses(m, batch["crop"], camera, keypoints_3d, codec), batch["R"], batch["t"])
            decoded = hp.decode_heatmaps(codec, maps.contiguous())
            error = np.linalg.norm(decoded.xy - batch["keypoints_crop"].numpy(), axis=-1)
            pixel_errors.extend(error[decoded.valid].tolist())
    model.train()
    if pixel_errors:
        print(f"network keypoints: median error {statistics.median(pixel_errors):.1f} crop px over "
              f"{len(pixel_errors)} decoded keypoints")
    return scores


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=300, help="optimisation steps (default 300)")
    ap.add_argument("--batch-size", type=int, default=16)
    ap.add_argument("--crop", type=int, default=64, help="crop size in px, a multiple of 4 (maps are crop / 4)")
    ap.add_argument("--workers", type=int, default=2, help="spawn DataLoader workers (0: load in this process)")
    ap.add_argument("--val-frames", type=int, default=64, help="held-out samples scored with ADD")
    ap.add_argument("--keypoints", type=int, default=16, help="FPS keypoints on the model")
    ap.add_argument("--sigma", type=float, default=1.5, help="target Gaussian's sigma, heatmap px")
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--threads", type=int, default=0, help="torch threads in this process (0: torch's default)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    if args.steps < 1 or args.batch_size < 1 or args.val_frames < 1 or args.workers < 0:
        ap.error("--steps, --batch-size and --val-frames must be >= 1, --workers >= 0")
    if args.crop < 16 or args.crop % STRIDE:
        ap.error(f"--crop must be a multiple of {STRIDE}, >= 16")
    if args.keypoints < 4 or not args.sigma > 0:
        ap.error("--keypoints must be >= 4 and --sigma > 0")
    torch.manual_seed(args.seed)
    if args.threads > 0:
        torch.set_num_threads(args.threads)

    mesh = hp.synth.demo_object()
    surface, _ = hp.sample_surface(mesh, 20000, seed=args.seed)
    keypoints_3d = np.ascontiguousarray(surface[hp.farthest_point_sampling(surface, args.keypoints)])
    camera = hp.CameraModel(K)
    codec = hp.HeatmapCodec(input_width=args.crop, input_height=args.crop, heatmap_width=args.crop // STRIDE,
                            heatmap_height=args.crop // STRIDE, sigma=args.sigma)
    scorer = hp.ObjectModel(mesh.vertices)

    training = RenderedCrops(mesh, keypoints_3d, camera, codec, args.steps * args.batch_size, seed=2 * args.seed + 1)
    held_out = RenderedCrops(mesh, keypoints_3d, camera, codec, args.val_frames, seed=2 * args.seed + 2)
    model = TinyHeatNet(args.keypoints)
    print(f"{args.steps} steps of {args.batch_size} {args.crop}x{args.crop} crops -> {args.keypoints} maps of "
          f"{codec.heatmap_width}x{codec.heatmap_height}; {args.workers} spawn workers", flush=True)

    losses = train(model, loader(training, args.batch_size, args.workers, shuffle=True), args.steps, args.lr)
    scores = validate(model, loader(held_out, args.batch_size, args.workers, shuffle=False), camera, keypoints_3d,
                      codec, scorer)
    print(f"loss: first step {losses[0]:.3f}, last step {losses[-1]:.3f}")
    print(f"targets through estimate_pose, ADD accuracy: {scores['targets'].summary()}")
    print(f"network ADD accuracy: {scores['network'].summary()}")
    return 0 if all(math.isfinite(x) for x in losses) else 1


if __name__ == "__main__":
    sys.exit(main())
