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
    stubbed |= {a.asname or a.name for n in tree.body if isinstance(n, ast.ImportFrom) and n.level == 1 for a in n.names}
    assert sorted(set(hp.__all__) - stubbed) == []
    undocumented = [n for n in hp.__all__ if callable(getattr(hp, n)) and not (getattr(hp, n).__doc__ or "").strip()]
    assert undocumented == []
    # The synth submodule: its own stub file, every public name in it, documented.
    synth_tree = ast.parse(open(os.path.join(os.path.dirname(STUBS), "synth.pyi")).read())
    synth_stubbed = {n.name for n in synth_tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    synth_public = {n for n in dir(hp.synth) if not n.startswith("_")}
    assert sorted(synth_public - synth_stubbed) == []
    assert [n for n in synth_public if not (getattr(hp.synth, n).__doc__ or "").strip()] == []


def test_import_is_fast():
    code = "import time; s = time.perf_counter(); import heatpose; print(time.perf_counter() - s)"
    best = min(float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                    env=dict(os.environ)).stdout) for _ in range(3))
    assert best < 0.3
