"""BOP19 dataset scoring from Python: the matching against a transcription of bop_toolkit's rule,
and the Python scorer example against the C++ evaluate_bop on the same dataset."""
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import heatpose as hp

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


@pytest.mark.skipif(not os.environ.get("HEATPOSE_EVALUATE_BOP"), reason="needs the C++ evaluate_bop (HEATPOSE_EVALUATE_BOP)")
def test_python_scorer_equals_the_cpp_evaluator(tmp_path):
    tool = os.environ["HEATPOSE_EVALUATE_BOP"]
    sample = tmp_path / "sample"
    subprocess.run([tool, "--make-sample", str(sample)], check=True, capture_output=True)
    cpp = subprocess.run([tool, "--dataset", str(sample), "--symmetric", "2", "--no-vsd"], check=True,
                         capture_output=True, text=True, cwd=tmp_path).stdout
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in [os.environ.get("PYTHONPATH", "")] if p))
    py = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", "score_bop.py"), "--dataset",
                         str(sample), "--symmetric", "2"], check=True, capture_output=True, text=True, env=env).stdout
    for name in ("AR_MSSD", "AR_MSPD"):
        theirs = re.search(rf"\| {name} \| ([0-9.]+) \|", cpp).group(1)
        ours = re.search(rf"\| {name} \| ([0-9.]+) \|", py).group(1)
        assert ours == theirs, (name, cpp, py)
