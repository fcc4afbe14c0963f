#!/usr/bin/env bash
# The first command to run: installs what the build needs (Debian), builds the demo in
# Release and runs it. The pictures go to build/release/demo/ (the demo prints the absolute
# path); extra arguments go to the demo (--frames N, --seed S, --noise PX, --outliers RATE,
# --out DIR, --help).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/deps.sh
heatpose_ensure_packages cmake g++ make libeigen3-dev nlohmann-json3-dev libstb-dev

# Only the demo is built here (the benchmarks are in the same preset: cmake --build --preset release).
cmake --preset release
cmake --build --preset release --target demo
build/release/examples/demo --out build/release/demo "$@"
