#!/usr/bin/env bash
# Speed-up of `odilab sweep` from 1 to 2 MPI ranks (issue 19 target: >= 95 % of the machine's
# ceiling). Runs the same sweep with 1 rank and with `mpirun -n 2` (one thread per rank),
# checks that both give the same bytes, and measures the machine's own ceiling in the same
# run: two independent single-threaded sweeps started together (two processes, nothing
# shared) against one alone; their throughput ratio is the most any 2-process job can gain
# here. It also times `mpirun -n 2` of a one-case sweep: the launcher's own start and end,
# which no scheduling removes. Default sweep: the shipped example, the arm_collision scenario
# under model mismatch x delay x noise x formulation (studies/configs/arm_collision_mismatch.ini,
# 216 robot cases of 3 s); CONFIG `short` runs it shortened to t_end = 1 s. Not registered in
# ctest (timing depends on the machine's load).
#
#   bench/studies/sweep_ranks.sh [PATH/TO/odilab] [CONFIG.ini|short] [REPEATS]
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
odilab="${1:-${here}/../../build/bin/odilab}"
config="${2:-}"
repeats="${3:-2}"
if [[ ! -x "${odilab}" ]]; then
  echo "sweep_ranks.sh: no odilab executable at ${odilab} (pass its path)" >&2
  exit 2
fi
if ! command -v mpirun >/dev/null; then
  echo "sweep_ranks.sh: mpirun not found (Debian: openmpi-bin)" >&2
  exit 2
fi
work="$(mktemp -d "${TMPDIR:-/tmp}/odilab_sweep_ranks_XXXXXX")"
trap 'rm -rf "${work}"' EXIT
example="${here}/../../studies/configs/arm_collision_mismatch.ini"
if [[ -z "${config}" ]]; then
  config="${example}"
elif [[ "${config}" == short ]]; then
  config="${work}/short.ini"
  sed -e 's/^t_end = 3/t_end = 1/' "${example}" >"${config}"
fi
# A one-case sweep (one 5 ms tick of the scalar loop) for the launcher's own cost.
printf '[formulation]\nxi = 1.2\nh_d = 0.04\n[run]\nh0 = 0.1\nh_target = -0.05\nt_end = 0.005\n[sweep]\nformulation = adaptive\n' \
  >"${work}/tiny.ini"
mpi=(mpirun -n 2 --oversubscribe)
if [[ "$(id -u)" -eq 0 ]]; then mpi+=(--allow-run-as-root); fi

now() { date +%s.%N; }
timed() {  # wall time of a command, its output discarded
  local s e
  s="$(now)"
  "$@" >/dev/null
  e="$(now)"
  echo "${e} - ${s}" | bc -l
}
sweep() {  # CONFIG OUT [LAUNCHER...]: a one-thread sweep of CONFIG into a fresh OUT
  local cfg="$1" out="$2"
  shift 2
  rm -rf "${out}"
  "$@" "${odilab}" sweep --config "${cfg}" --out "${out}" --threads 1 --progress never
}
both() {  # two independent single-threaded sweeps at once
  sweep "${config}" "${work}/pa" &
  local a=$!
  sweep "${config}" "${work}/pb"
  wait "${a}"
}
one() { timed sweep "${config}" "${work}/one"; }                        # one process, one thread
two() { timed sweep "${config}" "${work}/two" "${mpi[@]}"; }            # two ranks, one thread each
pair() { timed both; }                                                  # the ceiling's run
launcher() { timed sweep "${work}/tiny.ini" "${work}/tiny" "${mpi[@]}"; } # mpirun's own cost

min() { echo "if ($1 < $2) $1 else $2" | bc -l; }
t1=1000000000
t2=1000000000
tp=1000000000
tl=1000000000
for ((r = 0; r < repeats; ++r)); do
  t1="$(min "${t1}" "$(one)")"
  t2="$(min "${t2}" "$(two)")"
  tp="$(min "${tp}" "$(pair)")"
  tl="$(min "${tl}" "$(launcher)")"
done
if ! cmp -s "${work}/one/sweep.csv" "${work}/two/sweep.csv"; then
  echo "sweep_ranks.sh: 1 and 2 ranks gave different sweep.csv files" >&2
  exit 1
fi
cases="$(($(wc -l <"${work}/one/sweep.csv") - 1))"
speedup="$(echo "${t1} / ${t2}" | bc -l)"
ceiling="$(echo "2 * ${t1} / ${tp}" | bc -l)"
printf 'sweep of %d cases (%s), best of %d\n' "${cases}" "$(basename "${config}")" "${repeats}"
printf '  1 rank  x 1 thread : %7.3f s\n' "${t1}"
printf '  2 ranks x 1 thread : %7.3f s (mpirun, same bytes)\n' "${t2}"
printf '  speed-up           : %.3f\n' "${speedup}"
printf '  ceiling            : %.3f (two independent 1-thread sweeps at once: %.3f s for twice the work)\n' \
  "${ceiling}" "${tp}"
printf '  speed-up / ceiling : %.3f (target >= 0.95)\n' "$(echo "${speedup} / ${ceiling}" | bc -l)"
printf '  mpirun -n 2 of a one-case sweep: %.3f s (the launcher: %.1f %% of the 2-rank run)\n' \
  "${tl}" "$(echo "100 * ${tl} / ${t2}" | bc -l)"
