#!/bin/sh
# Live fuzzing with clang's libFuzzer (+ ASan/UBSan): the mesh readers (ply, obj), the
# network-output boundary (decode: view_from_dlpack + decode_heatmaps) and the pipeline
# (estimate_pose, RGB and RGB-D, fuzzed options).
#   scripts/fuzz.sh [seconds-per-target=300] [ply|obj|decode|estimate_pose|all=all]
# New crashing inputs land in build/fuzz/; add interesting ones to tests/fuzz/corpus/<target>/.
set -eu
seconds="${1:-300}"
which="${2:-all}"
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/build/fuzz"
mkdir -p "$out"
cxx="$(command -v clang++ || command -v clang++-14 || true)"
if [ -z "$cxx" ]; then echo "fuzz.sh: clang++ not found (apt-get install clang)" >&2; exit 1; fi
eigen="$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)"
for reader in ply obj decode estimate_pose; do
  [ "$which" = all ] || [ "$which" = "$reader" ] || continue
  bin="$out/fuzz_$reader"
  # shellcheck disable=SC2086
  "$cxx" -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$root/include" $eigen "$root/tests/fuzz/fuzz_$reader.cpp" -o "$bin"
  mkdir -p "$out/corpus_$reader"
  (cd "$out" && "$bin" -max_total_time="$seconds" -rss_limit_mb=1024 -max_len=65536 -timeout=10 \
    "$out/corpus_$reader" "$root/tests/fuzz/corpus/$reader")
done
