#!/usr/bin/env bash
# Side by side with YADE: the same particle count, 1 and 2 threads, ns per particle-step for both in
# one sitting, and the ratio. Installs Debian's yade if it is missing (a benchmark tool, not a build
# dependency). Run from the repository root after the build: tests/bench/peers/yade_vs_bpm2d.sh
# Nothing else should run beside it.
set -euo pipefail
cd "$(dirname "$0")/../../.."
steps=${STEPS:-2000}
if ! command -v yade >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends yade
fi
bench=$(./build/bpm2d bench --rmin-mm 0.25 --scenario small_ucs --steps "$steps" --no-load --no-limits --no-scaling)
printf '%s\n' "$bench" >&2
printf '%-10s %8s %16s %16s %8s\n' particles threads "bpm2d ns/p-st" "yade ns/p-st" ratio
for t in 1 2; do
  row=$(printf '%s\n' "$bench" | awk -v t="$t" '$1 ~ /^biotite_ucs/ && $4==t {print $2, $6}')
  n=${row% *}; ns=${row#* }
  y=$(yade -n -x -j"$t" tests/bench/peers/yade_ucs.py "$n" "$steps" 2>/dev/null | awk '$1=="yade"{print $3, $9}')
  yn=${y% *}; yns=${y#* }
  printf '%-10s %8s %16s %16s %8.1f   (yade: %s particles)\n' "$n" "$t" "$ns" "$yns" \
    "$(awk -v a="$yns" -v b="$ns" 'BEGIN{print a/b}')" "$yn"
done
