#!/usr/bin/env python3
"""Scores a BOP results CSV with bop_toolkit's BOP19 rules (MSSD, MSPD and ADD(-S) recalls), in Python.

    python3 examples/python/score_bop.py --dataset DIR [--results DIR/results.csv] [--image-width W]
                                         [--symmetric ID ...] [--split test]

DIR holds models_eval/ (or models/) with models_info.json and obj_XXXXXX.ply, test/<scene>/scene_gt.json,
scene_camera.json and (optionally) scene_gt_info.json, and test_targets_bop19.json. Estimates are chosen,
matched and pooled by heatpose's transcription of bop_toolkit (bop_select_estimates, bop_recalls); the
errors come from heatpose.ObjectModel. VSD needs depth rendering and is left to the C++ evaluate_bop.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

import heatpose as hp


def load_json(path):
    with open(path) as f:
        return json.load(f)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True, help="BOP-format dataset directory")
    ap.add_argument("--results", help="results CSV (default: DATASET/results.csv)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--image-width", type=int, default=0, help="MSPD's image width (default: 2 cx of the first camera)")
    ap.add_argument("--symmetric", type=int, nargs="*", default=[], help="object ids scored with ADD-S")
    ap.add_argument("--visib-gt-min", type=float, default=-1.0)
    args = ap.parse_args(argv)

    dataset = args.dataset
    models_dir = os.path.join(dataset, "models_eval")
    if not os.path.isdir(models_dir):
        models_dir = os.path.join(dataset, "models")
    info = load_json(os.path.join(models_dir, "models_info.json"))
    models = {}
    for key, entry in info.items():
        obj = int(key)
        mesh = hp.read_mesh(os.path.join(models_dir, f"obj_{obj:06d}.ply"))
        discrete = [np.reshape(s, (4, 4)) for s in entry.get("symmetries_discrete", [])]
        continuous = [(c["axis"], c["offset"]) for c in entry.get("symmetries_continuous", [])]
        symmetries = hp.symmetry_transformations(np.array(discrete).reshape(-1, 4, 4) if discrete else None,
                                                 continuous or None)
        models[obj] = hp.ObjectModel(mesh.vertices, symmetric=obj in args.symmetric, diameter=entry["diameter"],
                                     symmetries=symmetries)

    targets = np.array([[t["scene_id"], t["im_id"], t["obj_id"], t["inst_count"]]
                        for t in load_json(os.path.join(dataset, "test_targets_bop19.json"))], dtype=np.int64)
    ground_truths, gt_poses, cameras = {}, {}, {}
    for scene in sorted({int(s) for s in targets[:, 0]}):
        folder = os.path.join(dataset, args.split, f"{scene:06d}")
        scene_gt = load_json(os.path.join(folder, "scene_gt.json"))
        scene_camera = load_json(os.path.join(folder, "scene_camera.json"))
        info_path = os.path.join(folder, "scene_gt_info.json")
        gt_info = load_json(info_path) if os.path.exists(info_path) else {}
        for im, instances in scene_gt.items():
            key = (scene, int(im))
            visib = [g["visib_fract"] for g in gt_info.get(im, [])] or [1.0] * len(instances)
            ground_truths[key] = [(g["obj_id"], v) for g, v in zip(instances, visib)]
            gt_poses[key] = [(g["obj_id"], np.reshape(g["cam_R_m2c"], (3, 3)), np.asarray(g["cam_t_m2c"], float))
                             for g in instances]
            cameras[key] = np.reshape(scene_camera[im]["cam_K"], (3, 3))

    estimates = hp.read_bop_results_csv(args.results or os.path.join(dataset, "results.csv"))
    kept, est_ids = hp.bop_select_estimates(targets, estimates)
    width = args.image_width or round(2 * next(iter(cameras.values()))[0, 2])
    mssd, mspd, add = [], [], []
    for index, est_id in zip(kept, est_ids):
        scene, im, obj = (int(estimates[k][index]) for k in ("scene_id", "im_id", "obj_id"))
        R, t, score = estimates["R"][index], estimates["t"][index], float(estimates["score"][index])
        model = models[obj]
        e_mssd, e_mspd, e_add = {}, {}, {}
        for gt_id, (gt_obj, R_gt, t_gt) in enumerate(gt_poses[(scene, im)]):
            if gt_obj != obj:
                continue
            near = np.linalg.norm(t - t_gt) < model.diameter  # bop_toolkit's sphere pre-check
            e_mssd[gt_id] = model.mssd(R, t, R_gt, t_gt) / model.diameter if near else math.inf
            e_mspd[gt_id] = model.mspd(R, t, R_gt, t_gt, cameras[(scene, im)]) * 640.0 / width
            e_add[gt_id] = model.add_or_adds(R, t, R_gt, t_gt) / model.diameter if near else math.inf
        record = (scene, im, obj, int(est_id), score)
        mssd.append(record + (e_mssd,))
        mspd.append(record + (e_mspd,))
        add.append(record + (e_add,))

    ar = {
        "AR_MSSD": hp.bop_recalls(targets, ground_truths, mssd, hp.bop19_correct_thresholds(), 1, args.visib_gt_min),
        "AR_MSPD": hp.bop_recalls(targets, ground_truths, mspd, hp.bop19_mspd_thresholds(), 1, args.visib_gt_min),
    }
    add_recall = hp.bop_recalls(targets, ground_truths, add, [0.1], 1, args.visib_gt_min)
    print(f"{ar['AR_MSSD']['num_targets']} ground-truth targets, {len(kept)} estimates scored; MSPD width {width} px")
    print("| error | average recall |\n|---|---|")
    for name, r in ar.items():
        print(f"| {name} | {r['average_recall']:.4f} |")
    print(f"| ADD(-S) < 0.1 d | {100 * add_recall['average_recall']:.2f}% |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
