#!/usr/bin/env python3
"""Why DARK loses to argmax on the shipped network (README, "A learned network in the loop"):
per-keypoint errors, the radial bias of the decoded keypoints (negative: towards the
keypoints' centroid) and the resulting depth bias of the pose, for both decoders, on 150
held-out drill crops (the Python check's seed).

    PYTHONPATH=build/python /usr/bin/python3 examples/train/decoding_bias.py
"""
import json
import os
import sys

import numpy as np
import torch

import heatpose as hp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import train  # noqa: E402

MODEL = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "models",
                     "heatnet-small")


def main():
    manifest = json.load(open(os.path.join(MODEL, "manifest.json")))
    net = torch.jit.load(os.path.join(MODEL, manifest["model"]))
    torch.set_num_threads(2)
    mesh = hp.synth.demo_object()
    keypoints = np.loadtxt(os.path.join(MODEL, "keypoints_drill.txt"))
    frames = 150
    b = train.batch(mesh, keypoints, False, 0, frames, train.HELDOUT_SEED + 1000)
    with torch.no_grad():
        maps = net(train.to_input(b["images"]))[:, :train.KEYPOINTS].contiguous().numpy()
    codec = train.codec()
    truth = b["keypoints_crop"]
    outward = truth - truth.mean(1, keepdims=True)
    outward /= np.maximum(np.linalg.norm(outward, axis=-1, keepdims=True), 1e-9)
    model = hp.ObjectModel(mesh.vertices)
    print(f"{frames} held-out drill crops; crop px are 1/128 of the crop")
    print("| decoder | median keypoint error (crop px) | median radial error (crop px) | median depth error (mm) | ADD < 10% d |")
    print("|---|---|---|---|---|")
    for refinement in ("argmax", "dark"):
        d = hp.decode_heatmaps(codec, maps, refinement=refinement)
        options = hp.PipelineOptions(codec=codec.replace(decoding=hp.DecodeOptions(refinement=refinement)))
        crop = hp.CropOptions(output_width=train.INPUT, output_height=train.INPUT, padding=train.PADDING)
        error = d.xy - truth
        radial = (error * outward).sum(-1)[d.valid]
        dz, correct = [], 0
        for i in range(frames):
            e = hp.estimate_pose(maps[i], b["boxes"][i], train.CAMERA, keypoints, options=options, crop=crop)
            if e.success:
                dz.append(e.t[2] - b["t"][i][2])
                correct += model.add(e.R, e.t, b["R"][i], b["t"][i]) < model.threshold(0.1)
        print(f"| {refinement} | {np.median(np.linalg.norm(error, axis=-1)[d.valid]):.2f} | {np.median(radial):+.2f} | "
              f"{np.median(dz):+.1f} | {100 * correct / frames:.1f}% |")


if __name__ == "__main__":
    main()
