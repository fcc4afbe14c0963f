#!/usr/bin/env bash
# A learned network in the loop: installs LibTorch (Debian's libtorch-dev) and what the
# build needs, builds examples/libtorch_pose in Release and runs it with the shipped model
# (models/heatnet-small: no training here) on held-out rendered frames. Prints the table
# and ends with the "network: ..." line; the picture goes to build/release/network/.
# Extra arguments go to libtorch_pose (--frames N, --threads T, --model DIR, --help).
#
#   scripts/network.sh --triples   # the README's target / loss / decoder comparison instead
#
# --triples builds the Python module (scripts/python.sh's build), trains the three triples of
# examples/train/train.py with the same seeds and budget (4500 steps of 32 crops, about 16
# minutes each on 2 cores, CPU only) into build/triples/ and compares them
# (examples/train/compare_decoders.py).
# Retraining the shipped model (1.0 M parameters, 9000 steps, about 53 minutes on 2 cores):
#   scripts/python.sh && PYTHONPATH=build/python /usr/bin/python3 examples/train/train.py \
#     --widths 32 48 96 128 --head 64 --curve 1500 --decoding gaussian_fit
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/deps.sh

if [ "${1:-}" = "--triples" ]; then
  heatpose_ensure_packages cmake g++ make libeigen3-dev pybind11-dev python3-dev python3-numpy python3-torch
  cmake -S . -B build/python-cmake -DCMAKE_BUILD_TYPE=Release -DHEATPOSE_BUILD_PYTHON=ON \
    -DHEATPOSE_BUILD_TESTS=OFF -DHEATPOSE_BUILD_EXAMPLES=OFF -DHEATPOSE_BUILD_TOOLS=OFF \
    -DHEATPOSE_BUILD_BENCHMARKS=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DHEATPOSE_PYTHON_OUTPUT_DIR="$PWD/build/python"
  cmake --build build/python-cmake -j2
  for triple in focal-pixel mse-subpixel qfl-subpixel; do
    PYTHONPATH=build/python /usr/bin/python3 examples/train/train.py --triple "$triple" --steps 4500 \
      --out "build/triples/$triple" --eval-frames 100
  done
  PYTHONPATH=build/python /usr/bin/python3 examples/train/compare_decoders.py build/triples/focal-pixel \
    build/triples/mse-subpixel build/triples/qfl-subpixel
  exit 0
fi

heatpose_ensure_packages cmake g++ make libeigen3-dev nlohmann-json3-dev libstb-dev libtorch-dev
cmake --preset release
cmake --build --preset release --target libtorch_pose
build/release/examples/libtorch_pose --model models/heatnet-small --out build/release/network "$@"
