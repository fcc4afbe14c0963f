#!/usr/bin/env python3
"""Target / loss / decoder triples compared on held-out crops (README, "A learned network in
the loop"): for each trained model and each decoder, the drill's per-keypoint error, the
radial bias of its decoded keypoints (negative: towards the keypoints' centroid), the depth
bias of its pose and its ADD accuracy, and the can's ADD-S accuracy, heatpose's default
pipeline with only the refinement changed. 150 held-out crops per object (the Python check's
seed), crop px are 1/128 of the crop.

    PYTHONPATH=build/python /usr/bin/python3 examples/train/compare_decoders.py [MODEL_DIR ...]

MODEL_DIR defaults to models/heatnet-small; each holds a manifest.json written by train.py.
--gate instead counts, per decoder, the poses the validity gate accepts with its rescaled-image
test on and off: correct and wrong ones on the true boxes, and on the same maps read with
each box given as corners (x0, y0, x1, y1 taken for x, y, width, height).
"""
import argparse
import json
import os
import sys
import warnings

import numpy as np
import torch

import heatpose as hp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import train  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DECODERS = ("argmax", "dark", "gaussian_fit")


def load(directory):
    manifest = json.load(open(os.path.join(directory, "manifest.json")))
    net = torch.jit.load(os.path.join(directory, manifest["model"]))
    keypoints = [np.loadtxt(os.path.join(directory, o["keypoints_file"])) for o in manifest["objects"]]
    triple = manifest["training"].get("triple", train.DEFAULT_TRIPLE)
    return manifest, net, keypoints, triple


def held_out(objs, keypoints, frames):
    return [train.batch(mesh, keypoints[o], symmetric, 0, frames, train.HELDOUT_SEED + 1000)
            for o, (_, mesh, symmetric) in enumerate(objs)]


def rows(directory, frames):
    """One table row per decoder for the model in `directory`."""
    manifest, net, keypoints, triple = load(directory)
    objs = train.objects()
    batches = held_out(objs, keypoints, frames)
    with torch.no_grad():
        maps = [net(train.to_input(b["images"]))[:, o * train.KEYPOINTS:(o + 1) * train.KEYPOINTS].contiguous().numpy()
                for o, b in enumerate(batches)]
    codec = train.codec(triple)
    crop = hp.CropOptions(output_width=train.INPUT, output_height=train.INPUT, padding=train.PADDING)
    truth = batches[0]["keypoints_crop"]
    outward = truth - truth.mean(1, keepdims=True)
    outward /= np.maximum(np.linalg.norm(outward, axis=-1, keepdims=True), 1e-9)
    out = []
    for refinement in DECODERS:
        with warnings.catch_warnings():  # the mismatched decoders are measured on purpose
            warnings.simplefilter("ignore", hp.DecoderMismatchWarning)
            d = hp.decode_heatmaps(codec, maps[0], refinement=refinement)
        error = d.xy - truth
        radial = (error * outward).sum(-1)[d.valid]
        options = hp.PipelineOptions(codec=codec.replace(decoding=hp.DecodeOptions(refinement=refinement)))
        dz, accuracy = [], []
        for o, ((_, mesh, symmetric), b) in enumerate(zip(objs, batches)):
            model = hp.ObjectModel(mesh.vertices, symmetric=symmetric)
            correct = 0
            for i in range(frames):
                e = hp.estimate_pose(maps[o][i], b["boxes"][i], train.CAMERA, keypoints[o], options=options, crop=crop)
                if e.success:
                    if o == 0:
                        dz.append(e.t[2] - b["t"][i][2])
                    correct += model.add_or_adds(e.R, e.t, b["R"][i], b["t"][i]) < model.threshold(0.1)
            accuracy.append(correct / frames)
        matched = " (matched)" if refinement == manifest["codec"]["decoding"]["refinement"] else ""
        out.append(f"| {triple} | {refinement}{matched} | {np.median(np.linalg.norm(error, axis=-1)[d.valid]):.2f} | "
                   f"{np.median(radial):+.2f} | {np.median(dz):+.1f} | {np.median(np.abs(dz)):.1f} | "
                   f"{100 * accuracy[0]:.1f}% | {100 * accuracy[1]:.1f}% | {50 * (accuracy[0] + accuracy[1]):.1f}% |")
    return out


def gate_rows(directory, frames):
    """The rescaled-image test's cost and worth per decoder: accepted poses with it on and off."""
    manifest, net, keypoints, triple = load(directory)
    objs = train.objects()
    batches = held_out(objs, keypoints, frames)
    codec = train.codec(triple)
    crop = hp.CropOptions(output_width=train.INPUT, output_height=train.INPUT, padding=train.PADDING)
    out = []
    for o, ((name, mesh, symmetric), b) in enumerate(zip(objs, batches)):
        with torch.no_grad():
            maps = net(train.to_input(b["images"]))[:, o * train.KEYPOINTS:(o + 1) * train.KEYPOINTS].contiguous().numpy()
        model = hp.ObjectModel(mesh.vertices, symmetric=symmetric)
        boxes = np.asarray(b["boxes"], dtype=float)
        corners = boxes.copy()
        corners[:, 2:] = boxes[:, :2] + boxes[:, 2:]
        for refinement in DECODERS:
            cells = []
            for box_set in (boxes, corners):
                for check_scale in (True, False):
                    options = hp.PipelineOptions(codec=codec.replace(decoding=hp.DecodeOptions(refinement=refinement)))
                    options.pose.gate.check_scale = check_scale
                    correct = wrong = 0
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", hp.DecoderMismatchWarning)
                        for i in range(frames):
                            e = hp.estimate_pose(maps[i], box_set[i], train.CAMERA, keypoints[o], options=options,
                                                 crop=crop)
                            if e.success:
                                ok = model.add_or_adds(e.R, e.t, b["R"][i], b["t"][i]) < model.threshold(0.1)
                                correct, wrong = correct + ok, wrong + (not ok)
                    cells.append(f"{correct} / {wrong}")
            out.append(f"| {name} | {refinement} | " + " | ".join(cells) + " |")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="*", default=[os.path.join(ROOT, "models", "heatnet-small")])
    parser.add_argument("--frames", type=int, default=150, help="held-out crops per object (default: %(default)s)")
    parser.add_argument("--threads", type=int, default=2, help="torch threads (default: %(default)s)")
    parser.add_argument("--gate", action="store_true", help="the validity gate's rescaled-image test instead")
    args = parser.parse_args()
    if args.frames < 1:
        parser.error("--frames must be >= 1")
    torch.set_num_threads(args.threads)
    if args.gate:
        title = "accepted poses, correct / wrong (ADD(-S) < 10% d)"
        header = ["object", "decoder", "true boxes, test on", "true boxes, test off", "corner boxes, test on",
                  "corner boxes, test off"]
        table = gate_rows
    else:
        title = "keypoint columns: the drill, crop px (1/128 of the crop)"
        header = ["triple", "decoder", "median keypoint error", "median radial error", "median depth error (mm)",
                  "median abs depth error (mm)", "drill ADD < 10% d", "can ADD-S < 10% d", "mean"]
        table = rows
    print(f"{args.frames} held-out crops per object; {title}")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for directory in args.models:
        for row in table(directory, args.frames):
            print(row, flush=True)

if __name__ == "__main__":
    main()
