"""The package itself: stubs for every public name, docstrings, import time."""
import ast
import os
import subprocess
import sys

import heatpose as hp

STUBS = os.path.join(os.path.dirname(hp.__file__), "__init__.pyi")


def test_every_public_name_has_a_stub_and_a_docstring():
    tree = ast.parse(open(STUBS).read())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    stubbed |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}
    assert sorted(set(hp.__all__) - stubbed) == []
    undocumented = [n for n in hp.__all__ if callable(getattr(hp, n)) and not (getattr(hp, n).__doc__ or "").strip()]
    assert undocumented == []


def test_import_is_fast():
    code = "import time; s = time.perf_counter(); import heatpose; print(time.perf_counter() - s)"
    best = min(float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                    env=dict(os.environ)).stdout) for _ in range(3))
    assert best < 0.3
