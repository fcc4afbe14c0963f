"""The BOP19 evaluation from Python: the command line of the C++ tool heatpose-bop (tools/).

    python3 -m heatpose.bop --dataset DIR [--results FILE.csv] [--split test] [--out DIR] [--plot FILE]
                            [--dataset-name lmo] [--image-width N] [--symmetric 10,11]
                            [--visib-gt-min X] [--no-vsd]

Scores BOP-format pose estimates as bop_toolkit's eval_bop19_pose.py does (AR_VSD, AR_MSSD, AR_MSPD
and the BOP19 AR, pooled over the dataset's targets), and per object the LINEMOD-style ADD(-S) < 10%
d, ADD-S AUC, 2D projection and 5 cm 5 deg; writes the ADD(-S) recall curve as SVG. The arguments,
their defaults and every printed number are those of heatpose-bop (python/tests/test_bop.py checks
that the two agree on its sample): the same kernels (heatpose's bindings: the matching and recalls,
MSSD, MSPD, VSD on the model depth rendered by heatpose's rasterizer, bop_toolkit's tables of image
widths and symmetric objects) driven in the same order. Only --make-sample is left to the C++ tool.

Defaults: MSPD's image width from --image-width, else bop_toolkit's table by dataset name (the
folder's name unless --dataset-name), else the first depth image's width, else an error asking for
--image-width; ADD-S objects from --symmetric, else bop_toolkit's list for the dataset. Depth images
(<split>/<scene>/depth/<im>.png, 16-bit) are read with OpenCV (python3-opencv) when VSD or the
width needs them.
"""
import argparse
import json
import math
import os
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

import heatpose as hp

PROG = "heatpose.bop"
INF = math.inf
_LINEMOD = ["ape", "benchvise", "bowl", "cam", "can", "cat", "cup", "driller", "duck", "eggbox", "glue",
            "holepuncher", "iron", "lamp", "phone"]
Array = npt.NDArray[Any]
_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"]


class BopError(Exception):
    """A problem with the dataset or the results: printed as "error: ..." with exit code 1."""


# ---- The command line (heatpose-bop's, examples/common/args.hpp's rules) -------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # heatpose-bop's words and form, exit code 2
        if message.startswith("argument "):
            message = message[len("argument "):]
        if message.startswith("unrecognized arguments: "):
            word = message[len("unrecognized arguments: "):].split(" ")[0]
            message = f"unknown option '{word}'" if word.startswith("-") else f"unexpected argument '{word}'"
        sys.stderr.write(f"{PROG}: {message} (run with --help for the usage)\n")
        raise SystemExit(2)


def _integer(low: int, high: int) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not an integer") from None
        if text != text.strip() or not low <= value <= high:
            raise argparse.ArgumentTypeError(f"'{text}' is out of range [{low}, {high}]")
        return value
    return parse


def _real(low: float, high: float) -> Any:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
        if text != text.strip() or not math.isfinite(value) or not low <= value <= high:
            raise argparse.ArgumentTypeError(f"'{text}' is out of range [{low:g}, {high:g}]")
        return value
    return parse


def _text(text: str) -> str:
    if not text:
        raise argparse.ArgumentTypeError("needs a non-empty value")
    return text


def _id_list(text: str) -> List[int]:
    """--symmetric's "10,11" (heatpose-bop's syntax): non-negative integer ids, comma-separated."""
    ids = []
    for item in _text(text).split(","):
        if not item.isdigit() or not item.isascii() or int(item) > 2**31 - 1:
            raise argparse.ArgumentTypeError(f"'{item}' is not an object id")
        ids.append(int(item))
    return ids


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog=PROG, allow_abbrev=False, formatter_class=argparse.RawDescriptionHelpFormatter,
                 description=__doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n")[1])
    ap.add_argument("--make-sample", metavar="DIR", type=_text,
                    help="heatpose-bop only (the C++ tool writes the sample dataset); here an error")
    ap.add_argument("--dataset", metavar="DIR", type=_text, default=None,
                    help="the BOP dataset to score (models_eval/ or models/, <split>/, test_targets_bop19.json)")
    ap.add_argument("--results", metavar="FILE.csv", type=_text, default=None,
                    help="the estimates in BOP's CSV format (default: <dataset>/results.csv)")
    ap.add_argument("--split", metavar="NAME", type=_text, default="test",
                    help="the dataset's folder of test scenes (default: test)")
    ap.add_argument("--out", metavar="DIR", type=_text, default=".",
                    help="folder for recall_curve.svg, created if missing (default: .)")
    ap.add_argument("--plot", metavar="FILE", type=_text, default=None,
                    help="write the recall curve to exactly FILE instead of <out>/recall_curve.svg")
    ap.add_argument("--dataset-name", metavar="NAME", type=_text, default=None,
                    help="the BOP name for bop_toolkit's tables: image width, ADD-S objects (default: the dataset "
                         "folder's name)")
    ap.add_argument("--image-width", metavar="N", type=_integer(0, 1000000), default=0,
                    help="test image width N px, MSPD is scaled by 640 / N; 0 = bop_toolkit's width for the dataset, "
                         "else the first depth image's (an error if neither is known) (default: 0)")
    ap.add_argument("--symmetric", metavar="ID,ID", type=_id_list, default=None,
                    help="objects scored with ADD-S (default: bop_toolkit's list for the dataset)")
    ap.add_argument("--visib-gt-min", metavar="X", type=_real(-1.0, 1.0), default=-1.0,
                    help="keep ground truths with visib_fract >= X; < 0 = each target's inst_count most visible, as "
                         "bop_toolkit (default: -1)")
    ap.add_argument("--no-vsd", action="store_true",
                    help="skip AR_VSD (and so the BOP19 AR): no rendering, no depth images decoded (the first one "
                         "gives the MSPD width when the dataset table does not)")
    return ap


def shown_path(path: str) -> str:
    """A path as the user should read it: absolute and normalised (heatpose-bop's shown_path)."""
    return os.path.normpath(os.path.abspath(path))


# ---- Reading the dataset (the checks and messages of heatpose-bop's reader, tools/bop/dataset.cpp) --

def _load_json(path: str) -> Any:
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError:
        raise BopError(f"{path}: cannot open the file") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        line = getattr(e, "lineno", 1)
        raise BopError(f"{path}:{line}: malformed JSON ({e})") from None


def _object(value: Any, path: str) -> Dict[str, Any]:
    if not isinstance(value, dict):
        raise BopError(f"{path}:1: expected a JSON object at the top level")
    return value


def _numbers(value: Any, count: int) -> Optional[List[float]]:
    if not isinstance(value, list) or len(value) != count:
        return None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return None
    return [float(v) for v in value]


def _id_key(key: str) -> Optional[int]:
    return int(key) if key.isdigit() and key.isascii() and int(key) <= 2**31 - 1 else None


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def read_models_info(path: str) -> Dict[int, Dict[str, Any]]:
    """{obj_id: {diameter, name, discrete (S, 4, 4) or None, continuous [(axis, offset)]}}."""
    out = {}
    for key, o in _object(_load_json(path), path).items():
        obj = _id_key(key)
        if obj is None:
            raise BopError(f"{path}: object key '{key}' is not an id")
        diameter = o.get("diameter") if isinstance(o, dict) else None
        if not isinstance(diameter, (int, float)) or isinstance(diameter, bool) or not diameter > 0:
            raise BopError(f"{path}: object {key} needs a positive \"diameter\"")
        name = o.get("name", "")
        if not isinstance(name, str):
            raise BopError(f"{path}: object {key}: \"name\" must be a string")
        discrete = []
        for s in o.get("symmetries_discrete", []):
            v = _numbers(s, 16)
            if v is None:
                raise BopError(f"{path}: object {key}: a discrete symmetry must be 16 numbers")
            discrete.append(np.reshape(v, (4, 4)))
        continuous = []
        for s in o.get("symmetries_continuous", []):
            axis = _numbers(s.get("axis"), 3) if isinstance(s, dict) else None
            offset = _numbers(s.get("offset"), 3) if isinstance(s, dict) else None
            if axis is None or offset is None:
                raise BopError(f"{path}: object {key}: a continuous symmetry needs 3-number axis and offset")
            continuous.append((axis, offset))
        out[obj] = {"diameter": float(diameter), "name": name,
                    "discrete": np.array(discrete).reshape(-1, 4, 4) if discrete else None,
                    "continuous": continuous or None}
    return out


class Image:
    """One test image: its camera (fx, fy, cx, cy), depth scale and ground truths in gt_id order."""

    def __init__(self, camera: Tuple[float, float, float, float]) -> None:
        self.camera = camera
        self.depth_scale = 1.0
        self.gts: List[Tuple[int, Array, Array]] = []  # (obj_id, R, t)


def read_scene(folder: str, scene: int, images: Dict[Tuple[int, int], Image],
               gt_table: Dict[Tuple[int, int], List[Tuple[int, float]]]) -> bool:
    """One scene's scene_gt / scene_camera / scene_gt_info; whether scene_gt_info.json was there."""
    gt_path, cam_path = os.path.join(folder, "scene_gt.json"), os.path.join(folder, "scene_camera.json")
    info_path = os.path.join(folder, "scene_gt_info.json")
    scene_gt, cameras = _object(_load_json(gt_path), gt_path), _object(_load_json(cam_path), cam_path)
    visib: Dict[int, List[float]] = {}
    have_info = os.path.exists(info_path)
    for key, entries in (_object(_load_json(info_path), info_path) if have_info else {}).items():
        if _id_key(key) is None or not isinstance(entries, list):
            raise BopError(f"{info_path}: image {key} must hold a list")
        for a in entries:
            v = a.get("visib_fract") if isinstance(a, dict) else None
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise BopError(f"{info_path}: image {key}: every entry needs visib_fract")
            visib.setdefault(int(key), []).append(float(v))
    for key, annotations in sorted(scene_gt.items()):  # nlohmann::json's key order, as heatpose-bop
        im = _id_key(key)
        if im is None:
            raise BopError(f"{gt_path}: image key '{key}' is not an id")
        cam = cameras.get(key)
        cam = cam if isinstance(cam, dict) else {}
        k = _numbers(cam.get("cam_K"), 9)
        if k is None:
            raise BopError(f"{cam_path}: image {key} needs \"cam_K\" (9 numbers)")
        if not isinstance(annotations, list):
            raise BopError(f"{gt_path}: image {key} must hold a list of annotations")
        image = images.setdefault((scene, im), Image((k[0], k[4], k[2], k[5])))
        scale = cam.get("depth_scale")
        if isinstance(scale, (int, float)) and not isinstance(scale, bool):
            image.depth_scale = float(scale)
        for index, a in enumerate(annotations):
            r = _numbers(a.get("cam_R_m2c"), 9) if isinstance(a, dict) else None
            t = _numbers(a.get("cam_t_m2c"), 3) if isinstance(a, dict) else None
            if r is None or t is None or not _is_int(a.get("obj_id")):
                raise BopError(f"{gt_path}: image {key}, annotation {index}: needs cam_R_m2c (9 numbers), "
                               "cam_t_m2c (3 numbers) and an integer obj_id")
            gt_id = len(image.gts)
            image.gts.append((a["obj_id"], np.reshape(r, (3, 3)), np.array(t)))
            fractions = visib.get(im, [])
            gt_table.setdefault((scene, im), []).append((a["obj_id"], fractions[gt_id] if gt_id < len(fractions) else 1.0))
    return have_info


def read_targets(path: str) -> List[Tuple[int, int, int, int]]:
    j = _load_json(path)
    if not isinstance(j, list):
        raise BopError(f"{path}: expected a list of targets")
    out = []
    for index, t in enumerate(j):
        keys = ("scene_id", "im_id", "obj_id", "inst_count")
        if not isinstance(t, dict) or not all(_is_int(t.get(k)) for k in keys):
            raise BopError(f"{path}: target {index} needs integer scene_id, im_id, obj_id and inst_count")
        out.append((t["scene_id"], t["im_id"], t["obj_id"], t["inst_count"]))
    return out


def _cv2() -> Any:
    try:
        import cv2  # type: ignore[import]  # noqa: PLC0415
    except ImportError:
        raise BopError("reading the depth images needs OpenCV's Python module (Debian: python3-opencv); "
                       "pass --no-vsd and --image-width N to score without them") from None
    return cv2


def read_depth_png(path: str) -> Array:
    """A 16-bit single-channel PNG as uint16 (H, W)."""
    cv2 = _cv2()
    image: Optional[Array] = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if image is None:
        raise BopError(f"{path}: cannot read the image")
    if image.dtype != np.uint16 or image.ndim != 2:
        raise BopError(f"{path}: expected a 16-bit single-channel depth image, got {image.dtype} with shape {image.shape}")
    return image


def depth_path(dataset: str, split: str, scene: int, im: int) -> str:
    return os.path.join(dataset, split, f"{scene:06d}", "depth", f"{im:06d}.png")


def object_name(obj: int, info: Dict[str, Any], dataset_name: str) -> str:
    name = info["name"]
    if not name and dataset_name in ("lm", "lmo") and 1 <= obj <= 15:
        name = _LINEMOD[obj - 1]
    return (name or f"obj_{obj:06d}").replace("|", "\\|")


def _or_inf(f: Any, *args: Any) -> float:
    """f(*args), +inf where the C++ call's Expected holds an error (heatpose-bop's value_or(inf))."""
    try:
        return float(f(*args))
    except ValueError:
        return INF


# ---- The evaluation (heatpose-bop's evaluate(), tools/bop/evaluate.cpp, stage for stage) ----------

Record = Tuple[int, int, int, int, float, Dict[int, Any]]


def _recalls(targets: Array, gt_table: Any, records: Sequence[Record], thresholds: Sequence[float],
             values: int, visib_gt_min: float) -> Dict[str, Any]:
    try:
        return hp.bop_recalls(targets, gt_table, records, list(thresholds), values, visib_gt_min)
    except ValueError as e:
        raise BopError(str(e)) from None


def mspd_width(args: argparse.Namespace, dataset_name: str, images: Dict[Tuple[int, int], Image]) -> Tuple[int, str]:
    if args.image_width > 0:
        return args.image_width, "--image-width"
    width = hp.bop_test_image_width(dataset_name)
    if width > 0:
        return width, "bop_toolkit's table"
    for scene, im in sorted(images):
        path = depth_path(args.dataset, args.split, scene, im)
        if os.path.exists(path):
            return int(read_depth_png(path).shape[1]), "the depth images"
    raise BopError(f"MSPD needs the test image width: '{dataset_name}' is not in bop_toolkit's table and "
                   f"{os.path.join(args.dataset, args.split)} has no depth images; pass --image-width N")


def evaluate(args: argparse.Namespace) -> int:
    dataset = args.dataset
    name = args.dataset_name or os.path.basename(dataset.rstrip("/") or dataset)  # the folder's name
    models_dir = os.path.join(dataset, "models_eval")
    if not os.path.exists(models_dir):
        models_dir = os.path.join(dataset, "models")
    info = read_models_info(os.path.join(models_dir, "models_info.json"))
    try:
        estimates: Dict[str, Any] = hp.read_bop_results_csv(args.results)
    except (OSError, ValueError) as e:
        raise BopError(str(e)) from None

    symmetric_ids = hp.bop_symmetric_object_ids(name)
    symmetric_source = f"bop_toolkit's list for '{name}'"
    if args.symmetric is not None:
        symmetric_ids, symmetric_source = args.symmetric, "--symmetric"
    elif hp.bop_test_image_width(name) == 0:
        symmetric_source = f"none: '{name}' is not a known BOP dataset (pass --symmetric)"

    images: Dict[Tuple[int, int], Image] = {}
    gt_table: Dict[Tuple[int, int], List[Tuple[int, float]]] = {}
    split_dir = os.path.join(dataset, args.split)
    try:
        scenes = sorted(e.path for e in os.scandir(split_dir) if e.is_dir())
    except OSError as e:
        raise BopError(f"{split_dir}: {e.strerror}") from None
    have_gt_info = True
    for folder in scenes:
        scene = _id_key(os.path.basename(folder))
        if scene is not None:
            have_gt_info = read_scene(folder, scene, images, gt_table) and have_gt_info
    if not images:
        raise BopError(f"no ground truth found under {split_dir}")
    targets_path = os.path.join(dataset, "test_targets_bop19.json")
    have_targets = os.path.exists(targets_path)
    if have_targets:
        target_list = read_targets(targets_path)
    else:
        target_list = []
        for (scene, im), image in sorted(images.items()):
            counts: Dict[int, int] = {}
            for obj, _, _ in image.gts:
                counts[obj] = counts.get(obj, 0) + 1
            target_list += [(scene, im, obj, n) for obj, n in sorted(counts.items())]
    for scene, im, obj, _ in target_list:
        if (scene, im) not in images:
            raise BopError(f"target scene {scene} image {im} has no ground truth")
        if obj not in info:
            raise BopError(f"target object {obj} is not in models_info.json")
    targets = np.array(target_list, dtype=np.int64).reshape(-1, 4)

    models, meshes = {}, {}
    for obj, o in sorted(info.items()):
        file = f"obj_{obj:06d}.ply"
        try:
            meshes[obj] = hp.read_mesh(os.path.join(models_dir, file))
        except (OSError, ValueError) as e:
            raise BopError(str(e)) from None
        try:
            symmetries = hp.symmetry_transformations(o["discrete"], o["continuous"])
        except ValueError as e:
            raise BopError(f"models_info.json, object {obj}: {e}") from None
        try:
            models[obj] = hp.ObjectModel(meshes[obj].vertices, symmetric=obj in symmetric_ids, diameter=o["diameter"],
                                         symmetries=symmetries)
        except ValueError as e:
            raise BopError(f"{file}: {e}") from None

    width, width_source = mspd_width(args, name, images)

    kept, est_ids = hp.bop_select_estimates(targets, estimates)
    mssd: List[Record] = []
    mspd: List[Record] = []
    ad: List[Record] = []
    vsd: List[Record] = []
    taus = hp.bop19_correct_thresholds()  # VsdOptions' taus: BOP19's, numpy.arange(0.05, 0.51, 0.05)
    vsd_done = not args.no_vsd
    vsd_note = "" if vsd_done else "--no-vsd"
    if vsd_done and name == "itodd":
        vsd_note = "ITODD's delta is 5 mm; this run used 15 mm"
    gt_renders: Dict[Tuple[int, int, int], Array] = {}
    depth_image: Tuple[int, int] = (-1, -1)
    depth_test: Optional[Array] = None
    for index, est_id in zip(kept.tolist(), est_ids.tolist()):
        scene, im, obj = (int(estimates[k][index]) for k in ("scene_id", "im_id", "obj_id"))
        R, t, score = estimates["R"][index], estimates["t"][index], float(estimates["score"][index])
        image, model = images[(scene, im)], models[obj]
        base = (scene, im, obj, int(est_id), score)
        e_mssd: Dict[int, Any] = {}
        e_mspd: Dict[int, Any] = {}
        e_ad: Dict[int, Any] = {}
        e_vsd: Dict[int, Any] = {}
        if vsd_done and depth_image != (scene, im):
            depth_image, depth_test = (scene, im), None
            path = depth_path(dataset, args.split, scene, im)
            if not os.path.exists(path):
                vsd_done, vsd_note = False, f"no depth image {path}: no VSD"
            else:  # float32(png) * float32(depth_scale), as bop_toolkit and heatpose-bop
                depth_test = read_depth_png(path).astype(np.float32) * np.float32(image.depth_scale)
        d = model.diameter
        for gt_id, (gt_obj, R_gt, t_gt) in enumerate(image.gts):
            if gt_obj != obj:
                continue
            near = float(np.linalg.norm(t - t_gt)) < d  # eval_calc_errors' sphere test
            e_mssd[gt_id] = _or_inf(model.mssd, R, t, R_gt, t_gt) / d if near else INF
            e_mspd[gt_id] = _or_inf(model.mspd, R, t, R_gt, t_gt, image.camera)  # scaled below
            e_ad[gt_id] = _or_inf(model.add_or_adds, R, t, R_gt, t_gt) / d if near else INF
            if vsd_done and depth_test is not None:
                e_vsd[gt_id] = _vsd(depth_test, meshes[obj], model, image.camera, (R, t), (R_gt, t_gt),
                                    gt_renders, (scene, im, gt_id), obj)
        mssd.append(base + (e_mssd,))
        mspd.append(base + (e_mspd,))
        ad.append(base + (e_ad,))
        if vsd_done:
            vsd.append(base + (e_vsd,))
    scale = 640.0 / float(width)
    for record in mspd:
        for gt_id in record[5]:
            record[5][gt_id] *= scale

    correct, px = hp.bop19_correct_thresholds(), hp.bop19_mspd_thresholds()
    all_mssd = _recalls(targets, gt_table, mssd, correct, 1, args.visib_gt_min)
    all_mspd = _recalls(targets, gt_table, mspd, px, 1, args.visib_gt_min)
    print(f"BOP19 evaluation (bop_toolkit's rules): {all_mssd['num_targets']} ground-truth targets in {len(images)} "
          f"images, {len(kept)} estimates scored")
    print(f"  models: {models_dir}; targets: "
          f"{'test_targets_bop19.json' if have_targets else 'every instance (no test_targets_bop19.json)'}; "
          f"visib_gt_min {args.visib_gt_min:g}{'' if have_gt_info else ' (no scene_gt_info.json: visib_fract 1)'}")
    print(f"  MSPD image width {width} px ({width_source}); ADD-S objects: {symmetric_source}\n")
    print("| error | average recall |\n|---|---|")
    ar_vsd = math.nan
    if vsd_done:
        ar_vsd = _recalls(targets, gt_table, vsd, correct, len(taus), args.visib_gt_min)["average_recall"]
        print(f"| AR_VSD (delta 15 mm, 10 taus x 10 thresholds) | {ar_vsd:.4f} |")
    print(f"| AR_MSSD | {all_mssd['average_recall']:.4f} |\n| AR_MSPD | {all_mspd['average_recall']:.4f} |")
    if vsd_done:
        ar = float(np.mean([ar_vsd, all_mssd["average_recall"], all_mspd["average_recall"]]))
        print(f"| **BOP19 AR** = mean(AR_VSD, AR_MSSD, AR_MSPD) | **{ar:.4f}** |")
    else:
        print(f"| BOP19 AR | not computed ({vsd_note}) |")
    if vsd_done and vsd_note:
        print(f"\nnote: {vsd_note}")

    print("\n| id | name | metric | targets | ADD(-S) < 0.1d (%) | mean ADD(-S) (mm) | ADD-S AUC 0-100 mm (%) "
          "| proj < 5 px, sym (%) | 5cm 5deg, sym (%) | AR_VSD [0, 1] | AR_MSSD [0, 1] | AR_MSPD [0, 1] |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|")
    series = []
    fractions = hp.linear_thresholds(0.0, 0.3, 61)
    for obj in sorted({int(o) for o in targets[:, 2]}):
        row, line = _object_row(obj, targets, gt_table, images, estimates, kept, models[obj], info[obj], name,
                                (ad, mssd, mspd, vsd if vsd_done else None), args.visib_gt_min, fractions)
        print(row)
        series.append(line)
    print("\nsym: minimum over the object's symmetry transformations (models_info.json), as BOP's MSSD/MSPD")
    try:
        write_svg_plot(args.plot, series, "ADD(-S) recall vs threshold", "threshold (fraction of the diameter)",
                       "recall", x_max=0.3)
    except OSError:
        raise BopError(f"{shown_path(args.plot)}: cannot write the plot") from None
    print(f"\nrecall curve written to {shown_path(args.plot)}")
    return 0


def _vsd(depth_test: Array, mesh: Any, model: Any, camera: Tuple[float, ...], est: Tuple[Any, Any],
         gt: Tuple[Any, Any], gt_renders: Dict[Tuple[int, int, int], Array], key: Tuple[int, int, int],
         obj: int) -> List[float]:
    """VSD of one estimate against one ground truth, as eval_calc_errors: 1 for every tau when the
    two spheres' projections do not overlap, else on the model rendered at both poses (each ground
    truth rendered once)."""
    d = model.diameter
    if not hp.overlapping_sphere_projections(0.5 * d, est[1], gt[1]):
        return [1.0] * len(hp.bop19_correct_thresholds())
    h, w = depth_test.shape
    # Rendered as bop_toolkit renders: its OpenGL pixel (u, v) samples the image point
    # (u + 0.5, v + 0.5), heatpose's rasterizer (u, v); the principal point moved by -0.5 px
    # gives bop_toolkit's masks. vsd_error's distances keep the image's own camera.
    fx, fy, cx, cy = camera
    render_camera = (fx, fy, cx - 0.5, cy - 0.5)
    try:
        depth_est = hp.render_depth(mesh, est[0], est[1], render_camera, w, h)
        if key not in gt_renders:
            gt_renders[key] = hp.render_depth(mesh, gt[0], gt[1], render_camera, w, h)
    except ValueError as e:
        raise BopError(f"rendering object {obj} failed ({e})") from None
    try:
        return list(hp.vsd_error(depth_test, depth_est, gt_renders[key], camera, d))
    except ValueError as e:
        raise BopError(str(e)) from None


def _object_row(obj: int, targets: Array, gt_table: Any, images: Dict[Tuple[int, int], Image],
                estimates: Dict[str, Array], kept: Array, model: Any, info: Dict[str, Any], dataset_name: str,
                records: Tuple[List[Record], List[Record], List[Record], Optional[List[Record]]], visib_gt_min: float,
                fractions: Sequence[float]) -> Tuple[str, Dict[str, Any]]:
    """One line of the per-object table and its recall-curve series (heatpose-bop's per-object loop)."""
    ad, mssd, mspd, vsd = records
    t_obj = targets[targets[:, 2] == obj]

    def only(rs: Sequence[Record]) -> List[Record]:
        return [r for r in rs if r[2] == obj]

    ad_obj = only(ad)
    ad_obj_estimate = [int(kept[i]) for i, r in enumerate(ad) if r[2] == obj]
    correct = hp.bop19_correct_thresholds()
    add_recall = _recalls(t_obj, gt_table, ad_obj, [0.1], 1, visib_gt_min)
    try:
        assigned = hp.bop_assign(t_obj, gt_table, ad_obj, INF, 0, 1, visib_gt_min)
    except ValueError as e:
        raise BopError(str(e)) from None
    syms = model.symmetries if len(model.symmetries) else np.eye(4)[None]
    adds_mm: List[float] = []
    proj: List[float] = []
    curve_errors: List[float] = []
    cm_deg, add_sum, add_count = 0, 0.0, 0
    for i, g in enumerate(assigned.tolist()):
        if g < 0:
            continue
        record = ad_obj[i]
        image = images[(record[0], record[1])]
        _, R_gt, t_gt = image.gts[g]
        R, t = estimates["R"][ad_obj_estimate[i]], estimates["t"][ad_obj_estimate[i]]
        adds_mm.append(_or_inf(model.adds, R, t, R_gt, t_gt))
        curve_errors.append(_or_inf(model.add_or_adds, R, t, R_gt, t_gt))
        if math.isfinite(curve_errors[-1]):
            add_sum, add_count = add_sum + curve_errors[-1], add_count + 1
        best_proj, cm_deg_ok = INF, False
        for s in syms:  # the estimate turned by S: R' = R R_s, t' = R t_s + t
            R_turned, t_turned = R @ s[:3, :3], R @ s[:3, 3] + t
            best_proj = min(best_proj, _or_inf(hp.projection_error_2d, model.points, R_turned, t_turned, R_gt, t_gt,
                                               image.camera))
            cm_deg_ok = cm_deg_ok or hp.cm_degree_correct(R_turned, t_turned, R_gt, t_gt)
        proj.append(best_proj)
        cm_deg += 1 if cm_deg_ok else 0
    mean_add = f"{add_sum / add_count:.1f}" if add_count > 0 else "-"
    n_targets = add_recall["num_targets"]
    missing = max(0, n_targets - len(adds_mm))  # unassigned instances count as wrong
    adds_mm, proj, curve_errors = adds_mm + [INF] * missing, proj + [INF] * missing, curve_errors + [INF] * missing
    auc = hp.vocap_auc(adds_mm, 100.0) if n_targets > 0 else 0.0
    proj_ok = hp.accuracy(proj, 5.0) if n_targets > 0 else 0.0  # kProjectionThresholdPx
    vsd_cell = "-"
    if vsd is not None:
        vsd_cell = f"{_recalls(t_obj, gt_table, only(vsd), correct, len(correct), visib_gt_min)['average_recall']:.3f}"
    name = object_name(obj, info, dataset_name)
    ar_mssd = _recalls(t_obj, gt_table, only(mssd), correct, 1, visib_gt_min)["average_recall"]
    ar_mspd = _recalls(t_obj, gt_table, only(mspd), hp.bop19_mspd_thresholds(), 1, visib_gt_min)["average_recall"]
    row = (f"| {obj} | {name} | {'ADD-S' if model.symmetric else 'ADD'} | {n_targets} | "
           f"{100 * add_recall['average_recall']:.2f} | {mean_add} | {100 * auc:.2f} | {100 * proj_ok:.2f} | "
           f"{100.0 * cm_deg / n_targets if n_targets > 0 else 0.0:.2f} | {vsd_cell} | {ar_mssd:.3f} | {ar_mspd:.3f} |")
    line: Dict[str, Any] = {"label": f"{obj} {name}" + (" (ADD-S)" if model.symmetric else " (ADD)"), "x": [], "y": []}
    try:
        line["y"] = hp.recall_curve(curve_errors, [f * model.diameter for f in fractions])
        line["x"] = list(fractions)
    except ValueError:  # no errors: an empty line, as heatpose-bop
        pass
    return row, line


def write_svg_plot(path: str, series: Sequence[Dict[str, Any]], title: str, x_label: str, y_label: str,
                   x_max: float = 1.0) -> None:
    """The recall curves as an SVG line plot (the layout of examples/common/svg_plot.hpp)."""
    width, height, left, right, top, bottom = 640, 420, 70.0, 20.0, 40.0, 55.0
    pw, ph = width - left - right, height - top - bottom

    def sx(x: float) -> float:
        return left + x / x_max * pw

    def sy(y: float) -> float:
        return top + ph - y * ph

    out = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' font-family='sans-serif' "
           "font-size='12'>", "<rect width='100%' height='100%' fill='white'/>",
           f"<text x='{left + pw / 2:g}' y='22' font-size='15' text-anchor='middle'>{title}</text>"]
    for i in range(6):
        gx, gy = x_max * i / 5, i / 5
        out += [f"<line x1='{sx(gx):g}' y1='{top:g}' x2='{sx(gx):g}' y2='{top + ph:g}' stroke='#ddd'/>",
                f"<line x1='{left:g}' y1='{sy(gy):g}' x2='{left + pw:g}' y2='{sy(gy):g}' stroke='#ddd'/>",
                f"<text x='{sx(gx):g}' y='{top + ph + 18:g}' text-anchor='middle'>{gx:g}</text>",
                f"<text x='{left - 6:g}' y='{sy(gy) + 4:g}' text-anchor='end'>{gy:g}</text>"]
    out += [f"<rect x='{left:g}' y='{top:g}' width='{pw:g}' height='{ph:g}' fill='none' stroke='black'/>",
            f"<text x='{left + pw / 2:g}' y='{height - 12}' text-anchor='middle'>{x_label}</text>",
            f"<text transform='translate(18,{top + ph / 2:g}) rotate(-90)' text-anchor='middle'>{y_label}</text>"]
    for k, s in enumerate(series):
        points = "".join(f"{sx(x):.2f},{sy(y):.2f} " for x, y in zip(s["x"], s["y"]))
        out.append(f"<polyline fill='none' stroke='{_COLOURS[k % 5]}' stroke-width='2' points='{points}'/>")
    if series:
        box_w = 40 + 7.0 * max(len(s["label"]) for s in series)
        box_h = 8 + 18.0 * len(series)
        bx, by = left + pw - box_w - 10, top + ph - box_h - 10
        out.append(f"<rect x='{bx:g}' y='{by:g}' width='{box_w:g}' height='{box_h:g}' fill='white' fill-opacity='0.9' "
                   "stroke='#999'/>")
        for k, s in enumerate(series):
            ly = by + 13 + 18 * k
            out += [f"<line x1='{bx + 8:g}' y1='{ly:g}' x2='{bx + 32:g}' y2='{ly:g}' stroke='{_COLOURS[k % 5]}' "
                    "stroke-width='3'/>", f"<text x='{bx + 38:g}' y='{ly + 4:g}'>{s['label']}</text>"]
    out.append("</svg>\n")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line; returns the exit code (0, 1 for a problem with the data, 2 for a usage mistake)."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0)

    def mistake(what: str) -> int:
        sys.stderr.write(f"{PROG}: {what} (run with --help for the usage)\n")
        return 2

    if args.make_sample:
        return mistake("--make-sample: the sample dataset is written by the C++ tool (heatpose-bop --make-sample "
                       "DIR); score it here with --dataset DIR")
    if not args.dataset:
        return mistake("needs --dataset DIR")
    if not os.path.isdir(args.dataset):
        return mistake(f"--dataset: '{shown_path(args.dataset)}' is not a folder")
    args.results = args.results or os.path.join(args.dataset, "results.csv")
    if not args.plot:
        try:
            os.makedirs(args.out, exist_ok=True)
        except OSError as e:
            sys.stderr.write(f"{PROG}: --out: cannot create the folder '{args.out}' ({e.strerror})\n")
            return 1
        args.plot = os.path.join(args.out, "recall_curve.svg")
    try:
        return evaluate(args)
    except BopError as e:
        sys.stdout.flush()
        sys.stderr.write(f"error: {e}\n")
        return 1


if __name__ == "__main__":
    sys.exit(main())
