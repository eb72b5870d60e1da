#!/usr/bin/env bash
# Speed-up of `odilab sweep` from 1 to 2 threads (issue 3 target: >= 1.8). Runs the same sweep
# (5 s closed-loop runs at 200 Hz with exact stepping and sensor noise) with --threads 1 and
# --threads 2, checks that both give the same bytes, and prints the times and their ratio.
# It also measures the machine's own ceiling: two independent single-threaded sweeps started
# together (two processes, nothing shared) against one alone. Their throughput ratio is the
# most any 2-thread program can gain here (shared caches, memory bandwidth, frequency, or two
# virtual CPUs on one physical core all lower it below 2).
# Not registered in ctest (timing depends on the machine's load).
#
#   bench/studies/sweep_threads.sh [PATH/TO/odilab] [CASES_PER_FORMULATION] [REPEATS]
#
# Default binary: build/bin/odilab under the repository; default 5000 cases per formulation
# (4 formulations: 20000 runs, about 2 s on one core); each timing is the best of REPEATS
# (default 3) runs, alternating 1 and 2 threads, so that other load on the machine shows less.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
odilab="${1:-${here}/../../build/bin/odilab}"
per_formulation="${2:-5000}"
repeats="${3:-3}"
if [[ ! -x "${odilab}" ]]; then
  echo "sweep_threads.sh: no odilab executable at ${odilab} (pass its path)" >&2
  exit 2
fi
work="$(mktemp -d "${TMPDIR:-/tmp}/odilab_sweep_threads_XXXXXX")"
trap 'rm -rf "${work}"' EXIT

cat >"${work}/bench.ini" <<INI
# sweep_threads.sh: ${per_formulation} noisy runs of 5 s per formulation
[formulation]
xi = 1.2
phi_p = 12.5
phi_v = 12.5
h_d = 0.04
[run]
h0 = 0.1
h_target = -0.05
dt = 0.005
t_end = 5
[sensor]
noise_sigma = 1e-4
seed_mode = per-case
[sweep]
formulation = adaptive, damper, viability, cbf
seed = 1:${per_formulation}:${per_formulation}
INI

run() {  # run THREADS -> prints the wall time in seconds
  local threads="$1"
  local start end
  rm -rf "${work}/t${threads}"
  start="$(date +%s.%N)"
  "${odilab}" sweep --config "${work}/bench.ini" --out "${work}/t${threads}" \
    --threads "${threads}" --progress never >/dev/null
  end="$(date +%s.%N)"
  echo "${end} - ${start}" | bc -l
}

pair() {  # two independent 1-thread sweeps at once -> prints the wall time of both
  local start end
  rm -rf "${work}/pa" "${work}/pb"
  start="$(date +%s.%N)"
  "${odilab}" sweep --config "${work}/bench.ini" --out "${work}/pa" --threads 1 \
    --progress never >/dev/null &
  local a=$!
  "${odilab}" sweep --config "${work}/bench.ini" --out "${work}/pb" --threads 1 \
    --progress never >/dev/null
  wait "${a}"
  end="$(date +%s.%N)"
  echo "${end} - ${start}" | bc -l
}

cases=$((4 * per_formulation))
min() { echo "if ($1 < $2) $1 else $2" | bc -l; }
t1=1000000000
t2=1000000000
tp=1000000000
for ((r = 0; r < repeats; ++r)); do
  t1="$(min "${t1}" "$(run 1)")"
  t2="$(min "${t2}" "$(run 2)")"
  tp="$(min "${tp}" "$(pair)")"
done
if ! cmp -s "${work}/t1/sweep.csv" "${work}/t2/sweep.csv"; then
  echo "sweep_threads.sh: 1 and 2 threads gave different sweep.csv files" >&2
  exit 1
fi
ratio="$(echo "${t1} / ${t2}" | bc -l)"
printf 'sweep of %d cases (5 s at 200 Hz, exact stepping, noise), best of %d\n' "${cases}" "${repeats}"
printf '  1 thread : %7.3f s  (%8.0f cases/s)\n' "${t1}" "$(echo "${cases} / ${t1}" | bc -l)"
printf '  2 threads: %7.3f s  (%8.0f cases/s)\n' "${t2}" "$(echo "${cases} / ${t2}" | bc -l)"
ceiling="$(echo "2 * ${t1} / ${tp}" | bc -l)"
printf '  speed-up : %.2f (target >= 1.8; %s hardware threads)\n' "${ratio}" "$(nproc)"
printf '  ceiling  : %.2f (two independent 1-thread sweeps at once: %.3f s for twice the work)\n' \
  "${ceiling}" "${tp}"
printf '  speed-up / ceiling: %.2f\n' "$(echo "${ratio} / ${ceiling}" | bc -l)"
