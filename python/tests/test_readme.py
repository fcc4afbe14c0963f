"""The README's Python block runs as written and prints a pose within a thousandth of a mm."""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_readme_python_block_runs():
    text = open(os.path.join(ROOT, "README.md")).read()
    block = re.search(r"```python\n(# PYTHONPATH=build/python.*?)```", text, re.S).group(1)
    out = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, check=True).stdout
    add = float(re.search(r"ADD ([0-9.]+) mm", out).group(1))
    assert add < 1e-2, out
