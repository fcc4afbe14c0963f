"""BOP19 dataset scoring from Python: the matching against a transcription of bop_toolkit's rule,
VSD against a numpy transcription of bop_toolkit's pose_error.vsd, and heatpose.bop (python3 -m
heatpose.bop) against the C++ heatpose-bop on the same dataset: every printed number, by default."""
import json
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import heatpose as hp
from heatpose import bop

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def recalls_oracle(targets, ground_truths, records, thresholds):
    """bop_toolkit's eval_calc_scores for one error value, transcribed: valid gts are each image's
    inst_count most visible of the object; per (image, object) estimates in score order take the free
    valid gt of smallest error below the threshold (strict); recall = matches / valid gts."""
    inst = {}
    for s, i, o, n in targets:
        inst.setdefault((s, i), {})[o] = n
    valid = {}
    for key, objects in inst.items():
        gts = ground_truths.get(key, [])
        order = sorted(range(len(gts)), key=lambda g: -gts[g][1])  # stable
        left = dict(objects)
        ok = [False] * len(gts)
        for g in order:
            if left.get(gts[g][0], 0) > 0:
                ok[g] = True
                left[gts[g][0]] -= 1
        valid[key] = ok
    total = sum(sum(v) for v in valid.values())
    out = []
    for th in thresholds:
        groups = {}
        for r in records:
            groups.setdefault(r[:3], []).append(r)
        tp = 0
        for key, group in groups.items():
            group = sorted(group, key=lambda r: -r[4])
            taken = set()
            for r in group:
                best, best_e = None, th
                for gt_id in sorted(r[5]):
                    e = r[5][gt_id]
                    if valid[key[:2]][gt_id] and gt_id not in taken and e < best_e:
                        best, best_e = gt_id, e
                if best is not None:
                    taken.add(best)
                    tp += 1
        out.append(tp / total if total else 0.0)
    return out, total


def test_bop_recalls_match_the_transcribed_rule():
    rng = np.random.default_rng(31)
    targets, ground_truths, records = [], {}, []
    for im in range(30):
        objs = [(1, int(rng.integers(1, 3))), (2, 1)]
        gts = []
        for obj, count in objs:
            for _ in range(count + int(rng.integers(0, 2))):
                gts.append((obj, float(rng.choice([0.1, 0.5, 0.9, 0.5]))))
        ground_truths[(1, im)] = gts
        for obj, count in objs:
            targets.append((1, im, obj, count))
            for est in range(int(rng.integers(0, 3))):
                errors = {g: float(rng.choice([rng.uniform(0, 0.6), math.inf])) for g, (o, _) in enumerate(gts) if o == obj}
                records.append((1, im, obj, est, float(rng.choice([0.5, rng.uniform()])), errors))
    thresholds = hp.bop19_correct_thresholds()
    ours = hp.bop_recalls(np.array(targets), ground_truths, records, thresholds)
    oracle, total = recalls_oracle(targets, ground_truths, records, thresholds)
    assert ours["num_targets"] == total
    np.testing.assert_array_equal(ours["recalls"][0], oracle)
    assert ours["average_recall"] == pytest.approx(np.mean(oracle), abs=1e-15)
    with pytest.raises(ValueError, match="no target"):
        hp.bop_recalls(np.array(targets), ground_truths, [(9, 9, 9, 0, 1.0, {})], thresholds)


def test_select_estimates_keeps_the_best_scored_per_target():
    targets = np.array([[1, 0, 5, 2], [1, 1, 5, 1]])
    estimates = {"scene_id": [1, 1, 1, 1, 1], "im_id": [0, 0, 0, 1, 2], "obj_id": [5, 5, 5, 5, 5],
                 "score": [0.2, 0.9, 0.5, 0.1, 1.0]}
    index, est_id = hp.bop_select_estimates(targets, estimates)
    np.testing.assert_array_equal(index, [1, 2, 3])
    np.testing.assert_array_equal(est_id, [1, 2, 0])


def test_symmetry_transformations_follow_bop_toolkit():
    flip = np.diag([-1.0, -1.0, 1.0, 1.0])[None]
    assert hp.symmetry_transformations(flip).shape == (2, 4, 4)
    sym = hp.symmetry_transformations(None, [([0, 0, 1], [0, 0, 0])])
    assert sym.shape[0] == math.ceil(math.pi / 0.01)
    np.testing.assert_allclose(sym[0], np.eye(4), atol=1e-15)


# ---- VSD --------------------------------------------------------------------------------------

def vsd_oracle(depth_test, depth_est, depth_gt, K, diameter, delta=15.0, taus=None):
    """bop_toolkit's pose_error.vsd (visibility 'bop19', step cost, normalised by the diameter),
    transcribed from its rules: distance images from misc.depth_im_to_dist_im_fast, visibility
    masks from visibility._estimate_visib_mask (float32 differences)."""
    taus = hp.bop19_correct_thresholds() if taus is None else taus

    def distance(depth):
        xs, ys = np.meshgrid(np.arange(depth.shape[1]), np.arange(depth.shape[0]))
        rx, ry = (xs - K[0][2]) / np.float64(K[0][0]), (ys - K[1][2]) / np.float64(K[1][1])
        d = depth.astype(np.float64)
        return np.sqrt((rx * d) ** 2 + (ry * d) ** 2 + d ** 2)

    def visible(d_test, d_model):
        diff = d_model.astype(np.float32) - d_test.astype(np.float32)
        return np.logical_and(np.logical_or(diff <= delta, d_test == 0), d_model > 0)

    d_test, d_est, d_gt = distance(depth_test), distance(depth_est), distance(depth_gt)
    v_gt = visible(d_test, d_gt)
    v_est = np.logical_or(visible(d_test, d_est), np.logical_and(v_gt, d_est > 0))
    inter, union = np.logical_and(v_gt, v_est), np.logical_or(v_gt, v_est)
    if union.sum() == 0:
        return [1.0] * len(taus)
    dists = np.abs(d_gt[inter] - d_est[inter]) / diameter
    comp = union.sum() - inter.sum()
    return [(np.sum(dists >= tau) + comp) / float(union.sum()) for tau in taus]


def test_vsd_matches_a_numpy_transcription_of_bop_toolkit():
    rng = np.random.default_rng(7)
    h, w, K = 48, 64, [[500.0, 0, 31.7], [0, 505.0, 24.2], [0, 0, 1]]
    camera = (500.0, 505.0, 31.7, 24.2)
    depth_test = np.full((h, w), 1000, np.float32)           # a table at 1 m
    depth_test[5:9, :] = 0                                    # no measurement: counts as visible
    depth_gt = np.zeros((h, w), np.float32)
    depth_gt[10:40, 12:50] = 800 + rng.uniform(-20, 20, (30, 38)).astype(np.float32)
    depth_test[10:40, 12:50] = depth_gt[10:40, 12:50] + rng.normal(0, 3, (30, 38)).astype(np.float32)
    depth_test[30:40, 12:30] = 700                            # an occluder in front of part of the object
    depth_est = np.zeros((h, w), np.float32)
    depth_est[4:36, 16:56] = 805 + rng.uniform(-40, 40, (32, 40)).astype(np.float32)
    diameter = 120.0
    ours = hp.vsd_error(depth_test, depth_est, depth_gt, camera, diameter)
    oracle = vsd_oracle(depth_test, depth_est, depth_gt, K, diameter)
    assert len(ours) == 10 and 0 < min(ours) < max(ours) < 1  # the taus split the errors
    assert ours == oracle  # bit for bit: the same float64 / float32 arithmetic
    # Other delta and taus, as keywords; a 3x3 K as the camera.
    ours = hp.vsd_error(depth_test, depth_est, depth_gt, np.array(K), diameter, delta=5.0, taus=[0.1, 0.3])
    assert ours == vsd_oracle(depth_test, depth_est, depth_gt, K, diameter, delta=5.0, taus=[0.1, 0.3])


def test_vsd_closed_form_cases():
    camera = (400.0, 400.0, 15.5, 11.5)
    plane = np.zeros((24, 32), np.float32)
    plane[6:18, 8:24] = 600
    test = np.where(plane > 0, plane, 900).astype(np.float32)
    assert hp.vsd_error(test, plane, plane, camera, 100.0) == [0.0] * 10  # the estimate is the truth
    far = np.zeros_like(plane)
    far[0:4, 0:4] = 600
    assert hp.vsd_error(test, far, plane, camera, 100.0) == [1.0] * 10   # disjoint masks
    empty = np.zeros_like(plane)
    assert hp.vsd_error(test, empty, empty, camera, 100.0) == [1.0] * 10  # empty union: 1
    # The estimate 30 mm behind the truth, which the scene shows: visible through V_g, every
    # intersection pixel off by 30 mm times its ray length (>= 0.3 d, < 0.35 d).
    behind = np.where(plane > 0, plane + 30, 0).astype(np.float32)
    errors = hp.vsd_error(test, behind, plane, camera, 100.0)
    assert errors == [1.0 if tau <= 0.3 else 0.0 for tau in hp.bop19_correct_thresholds()]


def test_render_depth_of_a_plane_and_the_sphere_check():
    mesh = hp.Mesh(np.array([[-50.0, -50, 0], [50, -50, 0], [50, 50, 0], [-50, 50, 0]]), np.array([[0, 1, 2], [0, 2, 3]]))
    depth = hp.render_depth(mesh, np.eye(3), [0, 0, 500], (500.0, 500.0, 31.5, 23.5), 64, 48)
    assert depth.shape == (48, 64) and depth.dtype == np.float32
    # The square spans +-50 px around the centre: every pixel at z = 500 exactly.
    assert np.all(depth == 500)
    depth = hp.render_depth(mesh, np.eye(3), [0, 0, 2000], (500.0, 500.0, 31.5, 23.5), 64, 48)
    assert np.all(depth[(depth > 0)] == 2000) and depth[23, 31] == 2000 and depth[0, 0] == 0  # +-12.5 px
    assert hp.overlapping_sphere_projections(50.0, [0, 0, 500], [10, 0, 500])
    assert not hp.overlapping_sphere_projections(50.0, [0, 0, 500], [300, 0, 500])


def test_vsd_and_render_errors_name_the_argument():
    z = np.zeros((4, 5), np.float32)
    with pytest.raises(ValueError, match="depth_est is 4x6 but depth_test is 4x5"):
        hp.vsd_error(z, np.zeros((4, 6)), z, (500, 500, 2, 2), 10.0)
    with pytest.raises(ValueError, match="depth_gt: expected an \\(H, W\\) depth image"):
        hp.vsd_error(z, z, np.zeros((4, 5, 1)), (500, 500, 2, 2), 10.0)
    with pytest.raises(ValueError, match="vsd_error: diameter must be finite and > 0"):
        hp.vsd_error(z, z, z, (500, 500, 2, 2), 0.0)
    with pytest.raises(ValueError, match="vsd_error: options.delta must be finite"):
        hp.vsd_error(z, z, z, (500, 500, 2, 2), 10.0, delta=-1.0)
    with pytest.raises(ValueError, match=r"vsd_error: options.taus\[1\] must be finite and > 0"):
        hp.vsd_error(z, z, z, (500, 500, 2, 2), 10.0, taus=[0.1, 0.0])
    with pytest.raises(ValueError, match="render_depth: width and height must be in"):
        hp.render_depth(hp.synth.cylinder(30, 90, 12, 2), np.eye(3), [0, 0, 500], (500, 500, 2, 2), 0, 4)
    with pytest.raises(ValueError, match="t_gt: expected 3 numbers"):
        hp.overlapping_sphere_projections(1.0, [0, 0, 1], [0, 1])


def test_bop_tables_are_bop_toolkits():
    assert hp.bop_test_image_width("lmo") == 640 and hp.bop_test_image_width("tless") == 720
    assert hp.bop_test_image_width("itodd") == 1280 and hp.bop_test_image_width("mine") == 0
    assert hp.bop_symmetric_object_ids("lmo") == [10, 11] and hp.bop_symmetric_object_ids("mine") == []


# ---- heatpose.bop against the C++ heatpose-bop ------------------------------------------------

TOOL = os.environ.get("HEATPOSE_EVALUATE_BOP")
needs_tool = pytest.mark.skipif(not TOOL, reason="needs the C++ heatpose-bop (HEATPOSE_EVALUATE_BOP: its path)")


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    """heatpose-bop's BOP-format sample (2 objects, 40 images, depth images)."""
    path = tmp_path_factory.mktemp("bop") / "sample"
    subprocess.run([TOOL, "--make-sample", str(path)], check=True, capture_output=True)
    return path


def parse_scores(text):
    """The numbers both scorers print: the pooled ARs and each object's row."""
    scores = {}
    for name in ("AR_VSD", "AR_MSSD", "AR_MSPD"):
        m = re.search(rf"^\| {name}[^|]* \| ([0-9.]+) \|$", text, re.M)
        if m:
            scores[name] = float(m.group(1))
    m = re.search(r"^\| \*\*BOP19 AR\*\* = [^|]* \| \*\*([0-9.]+)\*\* \|$", text, re.M)
    if m:
        scores["AR"] = float(m.group(1))
    m = re.search(r"MSPD image width (\d+) px", text)
    scores["width"] = int(m.group(1))
    for row in re.findall(r"^\| (\d+) \| [^|]+ \| (ADD(?:-S)?) \| (.*) \|$", text, re.M):
        scores[f"object {row[0]}"] = (row[1],) + tuple(row[2].split(" | "))
    return scores


def run_cpp(args, cwd):
    return subprocess.run([TOOL] + args, capture_output=True, text=True, cwd=cwd)


def run_python(args, cwd):
    """python3 -m heatpose.bop, importing the heatpose under test (whatever the working directory)."""
    package_dir = os.path.dirname(os.path.dirname(os.path.abspath(hp.__file__)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([package_dir] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    return subprocess.run([sys.executable, "-m", "heatpose.bop"] + args, capture_output=True, text=True, cwd=cwd, env=env)


@needs_tool
def test_python_scorer_equals_the_cpp_evaluator_by_default(sample, tmp_path):
    cpp = run_cpp(["--dataset", str(sample), "--plot", str(tmp_path / "cpp.svg")], tmp_path)
    py = run_python(["--dataset", str(sample), "--plot", str(tmp_path / "py.svg")], tmp_path)
    assert cpp.returncode == 0 and py.returncode == 0, (cpp.stderr, py.stderr)
    theirs, ours = parse_scores(cpp.stdout), parse_scores(py.stdout)
    assert set(theirs) >= {"AR_VSD", "AR_MSSD", "AR_MSPD", "AR", "width", "object 1", "object 2"}, cpp.stdout
    assert theirs["width"] == 640  # the depth images' width: 'sample' is not in bop_toolkit's table
    assert ours == theirs, (cpp.stdout, py.stdout)
    # Everything else too: the same text up to the plot's path, and the same plot.
    assert py.stdout.replace("py.svg", "cpp.svg") == cpp.stdout
    assert (tmp_path / "py.svg").read_text() == (tmp_path / "cpp.svg").read_text()


@needs_tool
@pytest.mark.parametrize("args", [["--symmetric", "2,3", "--no-vsd"], ["--dataset-name", "lmo", "--visib-gt-min", "0.3"],
                                  ["--symmetric=1,2", "--image-width", "700", "--dataset-name", "tless"]])
def test_python_scorer_equals_the_cpp_evaluator_with_flags(sample, tmp_path, args, capsys):
    cpp = run_cpp(["--dataset", str(sample), "--plot", str(tmp_path / "c.svg")] + args, tmp_path)
    assert cpp.returncode == 0, cpp.stderr
    assert bop.main(["--dataset", str(sample), "--plot", str(tmp_path / "c.svg")] + args) == 0
    assert capsys.readouterr().out == cpp.stdout


@needs_tool
def test_mspd_width_needs_the_flag_without_table_or_depth_images(sample, tmp_path, capsys):
    bare = tmp_path / "bare"
    shutil.copytree(sample, bare)
    shutil.rmtree(bare / "test" / "000001" / "depth")
    cpp = run_cpp(["--dataset", str(bare), "--no-vsd", "--out", str(tmp_path)], tmp_path)
    assert bop.main(["--dataset", str(bare), "--no-vsd", "--out", str(tmp_path)]) == 1 == cpp.returncode
    err = capsys.readouterr().err
    assert "pass --image-width N" in err and err == cpp.stderr
    for extra in (["--image-width", "640"], ["--dataset-name", "lm"]):
        cpp = run_cpp(["--dataset", str(bare), "--plot", str(tmp_path / "c.svg")] + extra, tmp_path)
        assert bop.main(["--dataset", str(bare), "--plot", str(tmp_path / "c.svg")] + extra) == 0
        out = capsys.readouterr().out
        assert parse_scores(out) == parse_scores(cpp.stdout) and "AR_VSD" not in parse_scores(out)  # no depth: no VSD


def test_symmetric_takes_heatpose_bops_syntax():
    args = bop._parser().parse_args(["--dataset", "d", "--symmetric", "2,3"])
    assert args.symmetric == [2, 3]
    assert bop._parser().parse_args(["--symmetric=10"]).symmetric == [10]
    assert bop._parser().parse_args([]).symmetric is None  # bop_toolkit's list for the dataset


@pytest.mark.parametrize("argv, message", [
    (["--dataset", "{missing}"], "--dataset: '{missing}' is not a folder"),
    (["--dataset", ".", "--symmetric", "2,x"], "--symmetric: 'x' is not an object id"),
    (["--dataset", ".", "--symmetric", "2,"], "--symmetric: '' is not an object id"),
    (["--dataset", ".", "--symmetric", "2", "3"], "unexpected argument '3'"),
    (["--dataset", ".", "--image-width", "abc"], "--image-width: 'abc' is not an integer"),
    (["--dataset", ".", "--visib-gt-min", "2"], "--visib-gt-min: '2' is out of range [-1, 1]"),
    (["--bogus"], "unknown option '--bogus'"),
    ([], "needs --dataset DIR"),
    (["--make-sample", "x"], "--make-sample: the sample dataset is written by the C++ tool"),
])
def test_mistakes_are_messages_and_exit_2_not_tracebacks(tmp_path, argv, message):
    missing = str(tmp_path / "missing")
    argv = [a.replace("{missing}", missing) for a in argv]
    run = run_python(argv, tmp_path)
    assert run.returncode == 2, run
    assert run.stderr.startswith(f"heatpose.bop: {message.replace('{missing}', missing)}"), run.stderr
    assert run.stderr.endswith(" (run with --help for the usage)\n") and "Traceback" not in run.stderr
    assert run.stdout == ""


def write_mini_dataset(root, depth=True):
    """A one-object dataset written from Python: 2 images of a cylinder, the truth as the estimate."""
    mesh = hp.synth.cylinder(30, 90, 24, 4)
    (root / "models").mkdir(parents=True)
    hp.write_ply(str(root / "models" / "obj_000001.ply"), mesh)
    info = {"1": {"diameter": hp.point_diameter(mesh.vertices), "symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}]}}
    (root / "models" / "models_info.json").write_text(json.dumps(info))
    scene = root / "test" / "000001"
    (scene / "depth").mkdir(parents=True)
    gt, cam, rows = {}, {}, ["scene_id,im_id,obj_id,score,R,t,time"]
    for im in range(2):
        t = [10.0 * im, 0.0, 600.0]
        gt[str(im)] = [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": t, "obj_id": 1}]
        cam[str(im)] = {"cam_K": [500, 0, 80, 0, 500, 60, 0, 0, 1], "depth_scale": 1.0}
        rows.append(f"1,{im},1,0.9,1 0 0 0 1 0 0 0 1,{t[0] + 0.5} {t[1]} {t[2] + 1},0.1")
        if depth:
            import cv2
            d = hp.render_depth(mesh, np.eye(3), t, (500, 500, 80, 60), 160, 120)
            cv2.imwrite(str(scene / "depth" / f"{im:06d}.png"), np.where(d > 0, d, 1000).round().astype(np.uint16))
    (scene / "scene_gt.json").write_text(json.dumps(gt))
    (scene / "scene_camera.json").write_text(json.dumps(cam))
    (root / "results.csv").write_text("\n".join(rows) + "\n")
    return root


def test_a_dataset_written_in_python_scores_with_vsd(tmp_path, capsys):
    pytest.importorskip("cv2")
    data = write_mini_dataset(tmp_path / "mini")
    assert bop.main(["--dataset", str(data), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    scores = parse_scores(out)
    assert scores["width"] == 160 and "(the depth images)" in out  # 'mini' is in no table
    assert "every instance (no test_targets_bop19.json)" in out and "no scene_gt_info.json" in out
    assert 0 < scores["AR_VSD"] <= 1 and scores["AR_MSSD"] == 1.0 and scores["AR_MSPD"] == 1.0
    assert scores["AR"] == pytest.approx(np.mean([scores["AR_VSD"], 1.0, 1.0]), abs=1e-4)
    assert (tmp_path / "out" / "recall_curve.svg").read_text().startswith("<svg")


@pytest.mark.parametrize("damage, message", [
    (lambda d: (d / "results.csv").unlink(), "results.csv: cannot open the file"),
    (lambda d: (d / "models" / "models_info.json").write_text("{\n  \"1\": {"), "models_info.json:2: malformed JSON"),
    (lambda d: (d / "models" / "models_info.json").write_text('{"1": {"diameter": -1}}'), 'needs a positive "diameter"'),
    (lambda d: (d / "test" / "000001" / "scene_gt.json").write_text('{"0": [{"obj_id": 1}]}'), "needs cam_R_m2c"),
    (lambda d: (d / "test" / "000001" / "depth" / "000000.png").write_bytes(b"not a png"), "000000.png: cannot read"),
])
def test_bad_datasets_are_errors_with_exit_1(tmp_path, capsys, damage, message):
    pytest.importorskip("cv2")
    data = write_mini_dataset(tmp_path / "mini")
    damage(data)
    assert bop.main(["--dataset", str(data), "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and "Traceback" not in err, err
