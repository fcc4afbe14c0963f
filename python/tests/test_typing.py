"""Types: `mypy --strict` (Debian's python3-mypy) passes on the README's Python block, examples/python/
and python/tests/typed_usage.py against the package's stubs, and help() shows public names."""
import os
import re
import subprocess
import sys

import pytest

import heatpose as hp

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def test_mypy_strict_passes_on_the_readme_the_examples_and_typed_code(tmp_path):
    pytest.importorskip("mypy")
    text = open(os.path.join(ROOT, "README.md")).read()
    block = re.search(r"```python\n(# PYTHONPATH=build/python.*?)```", text, re.S).group(1)
    readme = tmp_path / "readme_block.py"
    readme.write_text(block)
    examples = os.path.join(ROOT, "examples", "python")
    files = [str(readme), os.path.join(HERE, "typed_usage.py")] + sorted(
        os.path.join(examples, f) for f in os.listdir(examples) if f.endswith(".py"))
    package_root = os.path.dirname(os.path.dirname(hp.__file__))  # where the stubs are (build or install)
    env = dict(os.environ, MYPYPATH=package_root)
    # torch is not what is checked: its stubs took 45 of the run's 50 s. Skipped, its names are
    # Any, so train_loop.py may subclass torch.nn.Module; heatpose's calls stay strictly typed.
    config = tmp_path / "mypy.ini"
    config.write_text("[mypy]\n[mypy-torch.*]\nfollow_imports = skip\nfollow_imports_for_stubs = True\n"
                      "[mypy-train_loop]\ndisallow_subclassing_any = False\n")
    run = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-error-summary", "--config-file", str(config),
                          "--cache-dir", str(tmp_path / "cache"), *files], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stdout + run.stderr


def test_a_type_error_is_caught():
    """The check can fail: a single-detection result used as a list, and a misspelt option."""
    pytest.importorskip("mypy")
    from mypy import api
    code = ("import heatpose as hp\nimport numpy as np\n"
            "r = hp.estimate_pose(np.zeros((8, 64, 64), np.float32), hp.CropTransform(0, 0, 1, 1, 256, 256),"
            " (1.0, 1.0, 0.0, 0.0), np.zeros((8, 3)))\n"
            "r[0]\n"
            "hp.DecodeOptions(refinment='dark')\n")
    out, _, status = api.run(["--strict", "--no-error-summary", "--cache-dir", "/dev/null", "-c", code])
    assert status == 1
    assert '"PipelineResult" is not indexable' in out and 'Unexpected keyword argument "refinment"' in out


def test_typed_usage_runs():
    run = subprocess.run([sys.executable, os.path.join(HERE, "typed_usage.py")], capture_output=True, text=True,
                         env=dict(os.environ))
    assert run.returncode == 0 and "typed usage ok" in run.stdout, run.stdout + run.stderr


def test_help_shows_public_names():
    for function in (hp.estimate_pose, hp.decode_heatmaps, hp.pose_from_keypoints, hp.solve_pnp_ransac, hp.gate_pose,
                     hp.render_heatmaps, hp.CropTransform.from_box):
        doc = function.__doc__
        assert "heatpose_python" not in doc and "(anonymous namespace)" not in doc, doc.splitlines()[0]
        assert ": handle" not in doc and ": object" not in doc, doc.splitlines()[0]
    assert "-> heatpose._heatpose.KeypointPoseResult" in hp.pose_from_keypoints.__doc__
    assert "options: Optional[heatpose._heatpose.PipelineOptions] = None" in hp.estimate_pose.__doc__
    assert "-> heatpose._heatpose.DecodedKeypoints" in hp.decode_heatmaps.__doc__
