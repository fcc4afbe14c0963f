#!/usr/bin/env bash
# A learned network in the loop: installs LibTorch (Debian's libtorch-dev) and what the
# build needs, builds examples/libtorch_pose in Release and runs it with the shipped model
# (models/heatnet-small: no training here) on held-out rendered frames. Prints the table
# and ends with the "network: ..." line; the picture goes to build/release/network/.
# Extra arguments go to libtorch_pose (--frames N, --threads T, --model DIR, --help).
# Retraining the model (about 15 minutes on 2 cores, CPU only):
#   scripts/python.sh && PYTHONPATH=build/python /usr/bin/python3 examples/train/train.py
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/deps.sh
heatpose_ensure_packages cmake g++ make libeigen3-dev nlohmann-json3-dev libstb-dev libtorch-dev

cmake --preset release
cmake --build --preset release --target libtorch_pose
build/release/examples/libtorch_pose --model models/heatnet-small --out build/release/network "$@"
