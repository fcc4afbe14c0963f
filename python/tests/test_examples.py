"""examples/python/train_loop.py, the training-loop example, runs at a tiny size as a user runs it: a spawn
DataLoader rendering crops and targets with heatpose, a few optimisation steps, validation decoded and
scored with ADD through heatpose."""
import math
import os
import re
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TRAIN_LOOP = os.path.join(ROOT, "examples", "python", "train_loop.py")


def test_training_loop_example_runs_at_a_tiny_size():
    pytest.importorskip("torch")
    run = subprocess.run([sys.executable, TRAIN_LOOP, "--steps", "3", "--batch-size", "4", "--crop", "64", "--workers",
                          "2", "--val-frames", "8", "--keypoints", "8"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    network = re.search(r"^network ADD accuracy: ([0-9.]+) \((\d+)/(\d+) frames", run.stdout, re.M)
    assert network, run.stdout
    assert math.isfinite(float(network.group(1))) and 0 <= float(network.group(1)) <= 1
    assert network.group(3) == "8"
    # the targets through the same decode -> pose -> ADD path: the wiring is right
    targets = re.search(r"^targets through estimate_pose, ADD accuracy: ([0-9.]+)", run.stdout, re.M)
    assert targets and float(targets.group(1)) >= 0.75, run.stdout
    losses = re.search(r"^loss: first step ([0-9.]+), last step ([0-9.]+)", run.stdout, re.M)
    assert losses and all(math.isfinite(float(x)) for x in losses.groups()), run.stdout


def test_training_loop_example_rejects_bad_sizes():
    pytest.importorskip("torch")
    run = subprocess.run([sys.executable, TRAIN_LOOP, "--crop", "30"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "--crop" in run.stderr
