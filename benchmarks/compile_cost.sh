#!/usr/bin/env bash
# Compile cost of including heatpose, as a user's translation unit pays it, in one run:
#   - `#include <Eigen/Dense>` parsed alone (-fsyntax-only): the baseline every ratio uses;
#   - the umbrella header parsed alone;
#   - every public header parsed alone (--all; default: the umbrella and the heavy ones);
#   - the README's pipeline TU (benchmarks/compile_cost/readme_pipeline.cpp) at -O2 -c,
#     header-only and in compiled mode (-DHEATPOSE_COMPILED_LIBRARY=1: extern templates);
#   - --application instead: the whole-application TU (benchmarks/compile_cost/
#     whole_application.cpp, every public entry point for float and double) at -O2 and -O3
#     -c, header-only and in compiled mode, with g++ and with clang++ (--cxx is not used:
#     each row's compiler also compiles its Eigen baseline), after each compiler's baseline.
# Each row is wall time and peak memory from /usr/bin/time -f "%e %M", the median of
# --repeat runs (default 1), and the ratio to the Eigen baseline compiled right before each
# run (median of the pairs). Runs one compile at a time.
#
#   benchmarks/compile_cost.sh [--all | --pipeline-only | --application] [--repeat N] [--cxx g++] [--markdown]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD

cxx=${CXX:-g++}
repeat=1
all=0
application=0
markdown=0
while [ $# -gt 0 ]; do
  case "$1" in
    --all) all=1 ;;
    --pipeline-only) all=-1 ;;
    --application) application=1 ;;
    --repeat) repeat=$2; shift ;;
    --cxx) cxx=$2; shift ;;
    --markdown) markdown=1 ;;
    -h|--help)
      awk 'NR > 1 && /^#/ {sub(/^# ?/, ""); print; next} NR > 1 {exit}' "${BASH_SOURCE[0]}"
      exit 0 ;;
    *) echo "compile_cost.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$repeat" in ''|*[!0-9]*|0) echo "compile_cost.sh: --repeat needs a positive integer, got '$repeat'" >&2; exit 2 ;; esac
if [ "$application" = 1 ] && [ "$all" != 0 ]; then
  echo "compile_cost.sh: --application replaces the header and pipeline rows; it does not combine with --all or --pipeline-only" >&2
  exit 2
fi
packages=(time g++ pkg-config libeigen3-dev)
[ "$application" = 1 ] && packages+=(clang)
source scripts/deps.sh
heatpose_ensure_packages "${packages[@]}"

eigen_inc=$(pkg-config --cflags-only-I eigen3 2>/dev/null || echo "-I/usr/include/eigen3")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(-std=c++17 $eigen_inc -I"$root/include")

eigen_args=()  # set below: the baseline TU, compiled before every measured compile

# one_compile <compiler> <args...>: runs one compile, sets t (s) and m (KB)
one_compile() {
  local compiler=$1; shift
  /usr/bin/time -f "%e %M" -o "$work/time" "$compiler" "$@" >/dev/null 2>"$work/err" || return 1
  read -r t m <"$work/time"
}

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

# measure <compiler> <label> <compiler args...>: prints "label seconds megabytes ratio". Each
# of the --repeat compiles is paired with a compile of the Eigen baseline right before it, by
# the same compiler, and the ratio is the median of the pairs' ratios: this VM's speed drifts
# by tens of percent within a run, and a ratio to a baseline measured minutes earlier would
# carry that drift.
measure() {
  local compiler=$1 label=$2; shift 2
  local times=() mems=() ratios=() i te
  for ((i = 0; i < repeat; i++)); do
    one_compile "$compiler" "${eigen_args[@]}" || { echo "compile_cost.sh: the Eigen baseline failed to compile ($compiler)" >&2; cat "$work/err" >&2; exit 1; }
    te=$t
    one_compile "$compiler" "$@" || { echo "compile_cost.sh: '$label' failed to compile:" >&2; cat "$work/err" >&2; exit 1; }
    times+=("$t"); mems+=("$m")
    ratios+=("$(awk -v a="$t" -v b="$te" 'BEGIN {printf "%.4f", a / b}')")
  done
  local tmed mmed rmed
  tmed=$(printf '%s\n' "${times[@]}" | median)
  mmed=$(printf '%s\n' "${mems[@]}" | median)
  rmed=$(printf '%s\n' "${ratios[@]}" | median)
  echo "$label $tmed $((mmed / 1024)) $rmed"
}

rows=()
tu() { printf '#include <%s>\n' "$1" >"$work/$2.cpp"; echo "$work/$2.cpp"; }

eigen_args=("${flags[@]}" -fsyntax-only "$(tu Eigen/Dense eigen)")
if [ "$application" = 1 ]; then
  # The whole application, with each compiler: its baseline, then -O2 / -O3, header-only /
  # compiled mode. Labels carry the compiler; the ratio is to that compiler's baseline.
  app="$root/benchmarks/compile_cost/whole_application.cpp"
  for compiler in g++ clang++; do
    rows+=("$(measure "$compiler" "Eigen/Dense(parse,$compiler)" "${eigen_args[@]}")")
    for opt in -O2 -O3; do
      rows+=("$(measure "$compiler" "application($opt,header-only,$compiler)" "${flags[@]}" "$opt" -c "$app" -o "$work/a.o")")
      rows+=("$(measure "$compiler" "application($opt,compiled-mode,$compiler)" "${flags[@]}" -DHEATPOSE_COMPILED_LIBRARY=1 "$opt" -c "$app" -o "$work/a.o")")
    done
  done
else
  rows+=("$(measure "$cxx" "Eigen/Dense(parse)" "${eigen_args[@]}")")
  if [ "$all" != -1 ]; then
    rows+=("$(measure "$cxx" "heatpose/heatpose.hpp(parse)" "${flags[@]}" -fsyntax-only "$(tu heatpose/heatpose.hpp umbrella)")")
  fi
  if [ "$all" = -1 ]; then
    headers=""
  elif [ "$all" = 1 ]; then
    headers=$(cd include && find heatpose -name '*.hpp' ! -path '*/detail/*' | sort)
  else
    headers="heatpose/solvers/epnp.hpp heatpose/robust/pnp_ransac.hpp heatpose/refine/refine_pose.hpp
heatpose/heatmap/decode.hpp heatpose/pipeline/estimate_pose.hpp heatpose/metrics/object_model.hpp heatpose/io/mesh.hpp"
  fi
  for h in $headers; do
    stem=$(echo "$h" | tr '/.' '__')
    rows+=("$(measure "$cxx" "$h(parse)" "${flags[@]}" -fsyntax-only "$(tu "$h" "$stem")")")
  done
  pipeline="$root/benchmarks/compile_cost/readme_pipeline.cpp"
  rows+=("$(measure "$cxx" "README-pipeline(-O2,header-only)" "${flags[@]}" -O2 -c "$pipeline" -o "$work/p.o")")
  # Compiled mode: the same TU seeing heatpose_compiled's extern template declarations (what
  # linking heatpose::heatpose built with HEATPOSE_COMPILED=ON adds); compiling is what is timed.
  rows+=("$(measure "$cxx" "README-pipeline(-O2,compiled-mode)" "${flags[@]}" -DHEATPOSE_COMPILED_LIBRARY=1 -O2 -c "$pipeline" -o "$work/p.o")")
fi

if [ "$markdown" = 1 ]; then
  echo "| translation unit | time (s) | peak memory (MB) | time / Eigen (paired) |"
  echo "|---|---|---|---|"
  for r in "${rows[@]}"; do
    echo "$r" | awk '{printf "| `%s` | %.2f | %d | %.1fx |\n", $1, $2, $3, $4}'
  done
else
  if [ "$application" = 1 ]; then heading="translation unit (median of $repeat)"; else heading="translation unit ($cxx, median of $repeat)"; fi
  printf '%-48s %9s %9s %8s\n' "$heading" "time s" "peak MB" "x Eigen"
  for r in "${rows[@]}"; do
    echo "$r" | awk '{printf "%-48s %9.2f %9d %7.1fx\n", $1, $2, $3, $4}'
  done
fi
