#!/usr/bin/env bash
# The C++ style (.clang-format: Google's, 120 columns, comments as written): formats every
# tracked C++ file in place, or with --check lists the ones that differ and fails
# (scripts/test.sh runs the check). Needs Debian's clang-format (14 here).
#
#   scripts/format.sh            # format in place
#   scripts/format.sh --check    # fail when a file is not formatted
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/deps.sh
heatpose_ensure_packages clang-format git
mapfile -t files < <(git ls-files '*.hpp' '*.cpp' '*.h' | grep -v '^tests/fuzz/corpus/')
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    if ! clang-format --dry-run --Werror "$f" > /dev/null 2>&1; then bad+=("$f"); fi
  done
  if [ ${#bad[@]} -gt 0 ]; then
    printf 'not formatted (run scripts/format.sh): %s\n' "${bad[@]}"
    exit 1
  fi
  echo "format: ${#files[@]} files formatted as .clang-format says"
else
  clang-format -i "${files[@]}"
fi
