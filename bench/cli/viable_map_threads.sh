#!/usr/bin/env bash
# Wall time of the whole `odilab viable-map` command, 1 thread against 2 threads.
#
# Usage: bench/cli/viable_map_threads.sh [ODILAB_BINARY] [REPEATS]
#   ODILAB_BINARY  default: ${BUILD_DIR:-build}/bin/odilab
#   REPEATS        runs of each configuration; the best (smallest) wall time is kept (default 3)
#
# Two cases:
#   linear     closed form, --phi-p 0 --phi-v 0, 1000 x 1000 states (1e6 points)
#   nonlinear  numerical (CVODE Adams, rtol 1e-8), default phi_p = phi_v = 12.5 1/m, 200 x 200
# Output goes to a temporary folder that is removed at the end. Not registered in ctest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
odilab=${1:-${BUILD_DIR:-$root/build}/bin/odilab}
repeats=${2:-3}
if [[ ! -x $odilab ]]; then
  echo "viable_map_threads.sh: no executable at $odilab (build first: scripts/build)" >&2
  exit 2
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/odilab_bench_XXXXXX")
trap 'rm -rf "$tmp"' EXIT

# Best wall time in seconds of `odilab viable-map ARGS... --threads T` over $repeats runs.
best_time() {
  local threads=$1
  shift
  local best=""
  for ((r = 0; r < repeats; ++r)); do
    local start end t
    start=$(date +%s.%N)
    "$odilab" viable-map "$@" --threads "$threads" --progress never --out "$tmp/t$threads" \
      >/dev/null
    end=$(date +%s.%N)
    t=$(echo "$end - $start" | bc -l)
    if [[ -z $best ]] || (($(echo "$t < $best" | bc -l))); then
      best=$t
    fi
  done
  printf '%.3f' "$best"
}

run_case() {
  local name=$1
  shift
  local t1 t2 points
  t1=$(best_time 1 "$@")
  points=$(($(wc -l <"$tmp/t1/viable_map.csv") - 1))
  t2=$(best_time 2 "$@")
  if ! cmp -s "$tmp/t1/viable_map.csv" "$tmp/t2/viable_map.csv"; then
    echo "viable_map_threads.sh: $name: CSV differs between 1 and 2 threads" >&2
    exit 1
  fi
  printf '%-10s %9d points   1 thread %8.3f s   2 threads %8.3f s   speed-up %.2f   (%.3g points/s on 2 threads)\n' \
    "$name" "$points" "$t1" "$t2" "$(echo "$t1 / $t2" | bc -l)" "$(echo "$points / $t2" | bc -l)"
}

echo "odilab viable-map, best of $repeats runs each, $(nproc) cores, binary $odilab"
run_case linear --xi 1.2 --phi-p 0 --phi-v 0 \
  --h0 -0.01:0.08:1000 --hd0 -0.6:0.2:1000
run_case nonlinear --xi 1.2 --h0 -0.01:0.08:200 --hd0 -0.6:0.2:200
