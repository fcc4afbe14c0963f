#!/usr/bin/env python3
"""Trains the small HeatNet shipped in models/heatnet-small, on CPU, and exports it. The
shipped one (1.0 M parameters, about 53 minutes on 2 cores):

    PYTHONPATH=build/python /usr/bin/python3 examples/train/train.py --out models/heatnet-small \
        --widths 32 48 96 128 --head 64 --curve 1500 --decoding gaussian_fit

Data: crops rendered by heatpose's rasterizer (heatpose.synth.make_training_batch: random
poses, detection jitter, random light, object colour and background) of the demo's drill
and can; 16 FPS keypoints per object (heatpose.farthest_point_sampling on 20k surface
points); targets, loss and decoder from one of TRIPLES (--triple; the shipped model is
"focal-pixel": the Gaussian peak on the nearest pixel, as CenterNet and the paper's focal loss
need, read back with argmax; examples/train/compare_decoders.py compares the triples). One
network serves both objects: channels [16 o, 16 o + 16) are object o's, and a sample's loss
uses its object's channels only. The can is symmetric, so its labels use the canonical pose
(canonical_z_symmetry). Writes heatnet_small.pt (TorchScript), manifest.json and the
keypoints files; prints a held-out ADD check at the end.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import heatpose as hp  # noqa: E402
from heatnet_small import HeatNetSmall, focal_sums, quality_focal_sum  # noqa: E402

CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)  # LINEMOD's
INPUT, HEATMAP, SIGMA, PADDING = 128, 32, 1.5, 1.15
MEAN, STD = 0.5, 0.25  # input = (rgb / 255 - MEAN) / STD
KEYPOINTS = 16
# Target / loss / decoder triples (README, "A learned network in the loop"). Each names the
# heatmap targets, the loss that fits them and the decoder matched to them; the manifest
# records the triple and the codec carries its targets and decoder.
TRIPLES = {
    # The paper's and CenterNet's: the Gaussian's peak on the nearest pixel, the focal loss
    # (positives are the pixels equal to 1), argmax. No sub-pixel information in the targets.
    "focal-pixel": {"peak_on_pixel": True, "loss": "focal", "decoding": "argmax"},
    # mmpose's (DARK, UDP): the Gaussian around the sub-pixel keypoint, MSE on the maps, DARK.
    "mse-subpixel": {"peak_on_pixel": False, "loss": "mse", "decoding": "dark"},
    # The Gaussian around the sub-pixel keypoint and the quality focal loss (Li et al. 2020,
    # GFL), the focal loss's form for soft targets: |t - p|^2 BCE(p, t), smallest at p = t, so
    # the maps keep the targets' shape and a Gaussian decoder can read the sub-pixel position.
    "qfl-subpixel": {"peak_on_pixel": False, "loss": "qfl", "decoding": "gaussian_fit"},
}
DEFAULT_TRIPLE = "focal-pixel"
DECODINGS = ("argmax", "quarter_offset", "dark", "soft_argmax", "gaussian_fit")
TRAIN_SEED, HELDOUT_SEED = 17, 2027
DEFAULT_WIDTHS, DEFAULT_HEAD = (24, 32, 64, 96), 48  # HeatNetSmall's


def objects():
    """(name, mesh, symmetric) of the two demo objects, as the C++ example builds them."""
    return [("drill", hp.synth.demo_object(), False), ("can", hp.synth.cylinder(50.0, 120.0, 48, 6), True)]


LOSS_NAMES = {"focal": "focal (alpha 2, beta 4)", "mse": "MSE (sum over the map / keypoints)",
              "qfl": "quality focal (beta 2)"}
WHY = {
    "focal-pixel": "the targets put the peak on the nearest pixel (CenterNet, for the focal loss); argmax is their "
                   "matched decoder. DARK assumes a Gaussian around the sub-pixel keypoint, but this network's blobs "
                   "are cut on the silhouette side, so DARK pulls keypoints inward and the pose away from the camera",
    "mse-subpixel": "the targets are Gaussians around the sub-pixel keypoint and MSE fits their shape: DARK, which "
                    "assumes that shape, is their matched decoder (mmpose)",
    "qfl-subpixel": "the targets are Gaussians around the sub-pixel keypoint and the quality focal loss keeps their "
                    "shape; GaussianFit reads the sub-pixel centre without the inward pull of blobs cut on the "
                    "silhouette side",
}
# The decoder recorded for a triple's targets when --decoding overrides the triple's.
WHY_DECODING = {
    ("focal-pixel", "gaussian_fit"):
        "the targets put the peak on the nearest pixel; the network spreads it over the pixels the image leaves "
        "uncertain, so the blob's centre follows the keypoint. GaussianFit reads that centre and ignores the side a "
        "silhouette cuts; measured better than argmax on this network's maps (examples/train/compare_decoders.py, "
        "libtorch_pose)",
    ("focal-pixel", "argmax"): WHY["focal-pixel"],
}


def select_keypoints(mesh):
    surface, _ = hp.sample_surface(mesh, 20000, seed=1)
    return surface[hp.farthest_point_sampling(surface, KEYPOINTS)]


def codec(triple=DEFAULT_TRIPLE, decoding=None):
    """The network's codec: the grid, the triple's targets and the decoder matched to them
    (`decoding` when given, else the triple's)."""
    t = TRIPLES[triple]
    return hp.HeatmapCodec(input_width=INPUT, input_height=INPUT, heatmap_width=HEATMAP, heatmap_height=HEATMAP,
                           sigma=SIGMA, target=hp.HeatmapTargetOptions(peak_on_pixel=t["peak_on_pixel"]),
                           decoding=hp.DecodeOptions(refinement=decoding or t["decoding"]))


def heatmap_loss(name, pred, targets):
    """The triple's loss over per-object (prediction, target) pairs: a sum over the maps' pixels
    divided by the number of keypoints (the focal loss: by its positives, heatmap/loss.hpp)."""
    if name == "focal":
        positive = negative = 0.0
        n = 0
        for p_, t_ in zip(pred, targets):
            p, q, k = focal_sums(p_, t_)
            positive, negative, n = positive + p, negative + q, n + k
        return -(positive + negative) / max(n, 1)
    keypoints = sum(t_.shape[0] * t_.shape[1] for t_ in targets)
    if name == "mse":
        return sum(((p_ - t_) ** 2).sum() for p_, t_ in zip(pred, targets)) / keypoints
    if name == "qfl":
        return sum(quality_focal_sum(p_, t_) for p_, t_ in zip(pred, targets)) / keypoints
    raise ValueError(f"unknown loss {name!r}")


def batch(mesh, keypoints, symmetric, first, count, seed):
    return hp.synth.make_training_batch(mesh, keypoints, CAMERA, input_width=INPUT, input_height=INPUT,
                                        first_index=first, count=count, seed=seed, canonical_z_symmetry=symmetric)


def to_input(images: np.ndarray) -> torch.Tensor:
    x = torch.from_numpy(images).permute(0, 3, 1, 2).float()
    return (x / 255.0 - MEAN) / STD


def evaluate(model, objs, keypoints, c, frames, seed):
    """ADD(-S) < 10% d on held-out samples, heatpose's default pipeline with the manifest's decoding."""
    model.eval()
    results = {}
    options = hp.PipelineOptions(codec=c)
    crop = hp.CropOptions(output_width=INPUT, output_height=INPUT, padding=PADDING)
    with torch.no_grad():
        for o, (name, mesh, symmetric) in enumerate(objs):
            b = batch(mesh, keypoints[o], symmetric, 0, frames, seed)
            maps = model(to_input(b["images"]))[:, o * KEYPOINTS:(o + 1) * KEYPOINTS].contiguous().numpy()
            model_points = hp.ObjectModel(mesh.vertices, symmetric=symmetric)
            correct = 0
            for i in range(frames):
                est = hp.estimate_pose(maps[i], b["boxes"][i], CAMERA, keypoints[o], options=options, crop=crop)
                if est.success:
                    e = model_points.add_or_adds(est.R, est.t, b["R"][i], b["t"][i])
                    correct += e < model_points.threshold(0.1)
            results[name] = correct / frames
    model.train()
    return results


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="models/heatnet-small", help="folder for the model (default: %(default)s)")
    parser.add_argument("--steps", type=int, default=9000, help="optimiser steps (default: %(default)s)")
    parser.add_argument("--batch", type=int, default=32, help="crops per step, half per object (default: %(default)s)")
    parser.add_argument("--lr", type=float, default=2e-3, help="Adam's peak learning rate (default: %(default)s)")
    parser.add_argument("--threads", type=int, default=2, help="torch threads (default: %(default)s)")
    parser.add_argument("--eval-frames", type=int, default=100, help="held-out frames per object at the end")
    parser.add_argument("--curve", type=int, default=0, metavar="N",
                        help="every N steps, the held-out check on --eval-frames frames (accuracy vs training time; "
                             "its time is not counted as training)")
    parser.add_argument("--triple", choices=sorted(TRIPLES), default=DEFAULT_TRIPLE,
                        help="target / loss / decoder triple (default: %(default)s)")
    parser.add_argument("--widths", type=int, nargs=4, default=list(DEFAULT_WIDTHS), metavar="W",
                        help="encoder widths at strides 2, 4, 8, 16 (default: %(default)s)")
    parser.add_argument("--head", type=int, default=DEFAULT_HEAD, help="decoder width at stride 4 (default: %(default)s)")
    parser.add_argument("--decoding", choices=DECODINGS, default=None,
                        help="the decoder the manifest records and the Python check uses (default: the triple's); "
                             "one that does not match the triple's targets (hp.decoder_mismatch) is refused")
    args = parser.parse_args()
    if min(args.widths) < 1 or args.head < 1:
        parser.error("--widths and --head must be >= 1")
    if args.steps < 1 or args.batch < 2 or args.batch % 2 or not (args.lr > 0) or args.curve < 0:
        parser.error("--steps >= 1, an even --batch >= 2, --lr > 0 and --curve >= 0 are needed")
    decoding = args.decoding or TRIPLES[args.triple]["decoding"]
    c = codec(args.triple, decoding)
    if (why := hp.decoder_mismatch(c, decoding)) is not None:
        parser.error(f"--decoding {decoding} on the {args.triple} triple: {why}")
    torch.manual_seed(TRAIN_SEED)
    torch.set_num_threads(args.threads)
    os.makedirs(args.out, exist_ok=True)

    objs = objects()
    keypoints = [select_keypoints(mesh) for _, mesh, _ in objs]
    triple = TRIPLES[args.triple]
    model = HeatNetSmall(len(objs) * KEYPOINTS, tuple(args.widths), args.head)
    optimiser = torch.optim.Adam(model.parameters(), lr=args.lr)
    warmup = max(1, args.steps // 50)
    schedule = torch.optim.lr_scheduler.LambdaLR(  # linear warm-up, then cosine to 2% of the peak
        optimiser, lambda s: min(1.0, (s + 1) / warmup) * (0.02 + 0.98 * 0.5 * (1 + math.cos(math.pi * s / args.steps))))
    half = args.batch // 2
    start = time.time()
    curve, paused = [], 0.0
    for step in range(args.steps):
        images, targets = [], []
        for o, (_, mesh, symmetric) in enumerate(objs):
            b = batch(mesh, keypoints[o], symmetric, step * half, half, TRAIN_SEED + o)
            maps, _ = hp.render_heatmaps(c, b["keypoints_crop"])  # the codec's targets
            images.append(b["images"])
            targets.append(torch.from_numpy(maps))
        pred = model(to_input(np.concatenate(images)))
        own = [pred[o * half:(o + 1) * half, o * KEYPOINTS:(o + 1) * KEYPOINTS] for o in range(len(objs))]
        loss = heatmap_loss(triple["loss"], own, targets)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
        if step % 100 == 0 or step == args.steps - 1:
            print(f"step {step:5d}  loss {loss.item():.4f}  lr {schedule.get_last_lr()[0]:.2e}  "
                  f"{time.time() - start - paused:6.0f} s", flush=True)
        if args.curve and (step + 1) % args.curve == 0 and step + 1 < args.steps:
            t0 = time.time()
            point = evaluate(model, objs, keypoints, c, args.eval_frames, HELDOUT_SEED + 1000)
            paused += time.time() - t0
            curve.append({"steps": step + 1, "seconds": round(time.time() - start - paused), "add_accuracy": point})
            print(f"curve: step {step + 1} at {curve[-1]['seconds']} s:",
                  ", ".join(f"{k} {100 * v:.1f}%" for k, v in point.items()), flush=True)
    seconds = time.time() - start - paused

    model.eval()
    scripted = torch.jit.script(model)
    scripted.save(os.path.join(args.out, "heatnet_small.pt"))
    for (name, _, _), k in zip(objs, keypoints):
        np.savetxt(os.path.join(args.out, f"keypoints_{name}.txt"), k, fmt="%.6f",
                   header="x y z (mm, object frame), one keypoint per line, in channel order")
    accuracy = evaluate(model, objs, keypoints, c, args.eval_frames, HELDOUT_SEED + 1000)
    manifest = {
        "model": "heatnet_small.pt",
        "format": "TorchScript (torch 1.13)",
        "input": {"width": INPUT, "height": INPUT, "layout": "NCHW", "dtype": "float32", "channels": "RGB",
                  "normalisation": "(rgb / 255 - mean) / std", "mean": MEAN, "std": STD},
        "network": {"class": "HeatNetSmall", "widths": list(args.widths), "head": args.head,
                    "parameters": sum(p.numel() for p in model.parameters())},
        "output": {"layout": "NKHW", "dtype": "float32", "activation": "sigmoid", "stride": INPUT // HEATMAP},
        "codec": {"input_width": INPUT, "input_height": INPUT, "heatmap_width": HEATMAP, "heatmap_height": HEATMAP,
                  "sigma": SIGMA, "alignment": "pixel_area",
                  "target": {"peak_on_pixel": triple["peak_on_pixel"]},
                  "decoding": {"refinement": decoding,
                               "why": WHY_DECODING.get((args.triple, decoding), WHY[args.triple]
                                                       if decoding == triple["decoding"] else "chosen with --decoding")}},
        "crop": {"padding": PADDING, "aspect": "keep", "box_origin": "pixel_centre"},
        "camera": {"fx": CAMERA[0], "fy": CAMERA[1], "cx": CAMERA[2], "cy": CAMERA[3], "width": 640, "height": 480},
        "objects": [{"name": name, "first_channel": o * KEYPOINTS, "keypoints": KEYPOINTS,
                     "keypoints_file": f"keypoints_{name}.txt", "symmetric": sym, "canonical_z_symmetry": sym,
                     "train_seed": TRAIN_SEED + o}
                    for o, (name, _, sym) in enumerate(objs)],
        "heldout_seed": HELDOUT_SEED,
        "training": {"command": "PYTHONPATH=build/python /usr/bin/python3 examples/train/train.py " + " ".join(sys.argv[1:]),
                     "steps": args.steps, "batch": args.batch, "lr": args.lr, "threads": args.threads,
                     "torch_seed": TRAIN_SEED, "seconds": round(seconds), "triple": args.triple,
                     "loss": LOSS_NAMES[triple["loss"]],
                     "python_check_decoding": decoding,
                     "python_check_add_accuracy": accuracy,
                     "curve": curve + [{"steps": args.steps, "seconds": round(seconds), "add_accuracy": accuracy}]},
    }
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")
    size = os.path.getsize(os.path.join(args.out, "heatnet_small.pt"))
    print(f"trained {args.steps} steps in {seconds:.0f} s; wrote {os.path.abspath(args.out)} ({size / 1e6:.2f} MB model)")
    print(f"held-out ADD(-S) < 10% d (Python check, default pipeline, {decoding} decoding):",
          ", ".join(f"{k} {100 * v:.1f}%" for k, v in accuracy.items()))


if __name__ == "__main__":
    main()
