#!/usr/bin/env bash
# The Python module: installs its Debian packages, builds it into build/python (so that
# PYTHONPATH=build/python python3 -c "import heatpose" works), runs its pytest suite, installs
# it into a staging prefix and imports it from there. Uses Debian's /usr/bin/python3 (where
# python3-numpy lives), whatever python3 is first on PATH; override with PYTHON=...
#
#   scripts/python.sh            # build + tests
#   scripts/python.sh --bench    # also python/benchmarks/bench_python.py
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD
source scripts/deps.sh
heatpose_ensure_packages cmake g++ make libeigen3-dev pybind11-dev python3-dev python3-numpy python3-pytest python3-pytest-xdist python3-scipy python3-opencv python3-torch python3-mypy
python=${PYTHON:-/usr/bin/python3}

cmake -S . -B build/python-cmake -DCMAKE_BUILD_TYPE=Release -DHEATPOSE_BUILD_PYTHON=ON \
  -DHEATPOSE_BUILD_TESTS=OFF -DHEATPOSE_BUILD_EXAMPLES=OFF -DHEATPOSE_BUILD_TOOLS=OFF -DHEATPOSE_BUILD_BENCHMARKS=OFF \
  -DHEATPOSE_WERROR=ON \
  -DPYTHON_EXECUTABLE="$python" -DHEATPOSE_PYTHON_OUTPUT_DIR="$root/build/python"
cmake --build build/python-cmake -j2

# The C++ evaluator (tools/heatpose_bop.cpp), when a dev build has it, lets the suite compare the
# Python BOP scorer with it.
if [ -x build/dev/tools/heatpose-bop ]; then export HEATPOSE_EVALUATE_BOP="$root/build/dev/tools/heatpose-bop"; fi
# Two workers (pytest-xdist), one per core: 60 s against 85 s serial.
PYTHONPATH="$root/build/python" "$python" -m pytest -q -n 2 python/tests

stage="$root/build/python-stage"
rm -rf "$stage"
cmake --install build/python-cmake --prefix "$stage" > /dev/null
PYTHONPATH="$stage/lib/python3/dist-packages" "$python" -c \
  "import heatpose, os; assert heatpose.__file__.startswith('$stage'), heatpose.__file__; print('installed:', os.path.dirname(heatpose.__file__))"
PYTHONPATH="$root/build/python" "$python" examples/python/make_targets.py --crops 8 --out "$root/build/python/targets.npz"

if [ "${1:-}" = "--bench" ]; then
  PYTHONPATH="$root/build/python" "$python" python/benchmarks/bench_python.py
fi
