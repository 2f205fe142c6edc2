#!/usr/bin/env bash
# The house style (.clang-format) over every C++ file of src/ and tests/: lists the files that
# clang-format would change and exits 1 if there are any. `clang-format -i FILE` mends one.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format > /dev/null; then
  echo "check_format.sh: clang-format is not installed (assets/debian-packages.txt lists it)" >&2
  exit 1
fi
mapfile -d '' files < <(find src tests \( -name '*.cpp' -o -name '*.h' \) -print0 | sort -z)
# One clang-format for all: it names each place it would change as "FILE:LINE:COL: error: ...".
if out=$(clang-format --dry-run -Werror "${files[@]}" 2>&1); then
  exit 0
fi
echo "$out" | grep -o '^[^:]*:[0-9]*:[0-9]*: error' | cut -d: -f1 | sort -u |
  while read -r f; do echo "not in the house style: $f (clang-format -i $f)"; done
echo "$out" | grep -q ': error' || echo "$out"
exit 1
