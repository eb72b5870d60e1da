#!/usr/bin/env python3
"""Strong scaling of `mpirun -n N odilab sweep` from measured case times (docs/sweep.md,
"Scaling").

A discrete-event simulation of the distributed journal (studies/src/sweep_journal_distributed.cpp)
as it is written: rank 0 serves chunks of up to `chunk * threads` cases in case order (smaller
near the end of the queue) to whichever rank asks first, each request costing it `service`
seconds (serialised: rank 0 is one MPI thread), each remote rank holding one chunk in hand
beyond the one it computes, and computes chunks itself; a rank's chunk takes the sum of its
case times divided by its threads (parallel_for_chunks balances a chunk within a rank); the
journal is appended at `bytes_per_case * cases/s`. The case times are drawn (with replacement,
seeded) from a measured distribution (bench/studies/sweep_case_times), scaled to a workload's
mean.

Before its first case every rank reads and checks every case of the sweep
(scenario_sweep.cpp: read_scenario of each case, the robot read once): `setup` seconds per
case, paid by all ranks at once, so it adds cases * setup to the makespan whatever N is (the
Amdahl term of a sweep with many short cases).

Efficiency E(N) = total case time / (N * threads * makespan). Prints E(N) for N = 1 .. 1024
and the largest N with E >= 0.9, for each workload.

    bench/studies/scaling_model.py CASE_TIMES.csv [SERVICE_S] [BYTES_PER_CASE] [SETUP_S]
"""
import csv
import heapq
import random
import sys


def chunk_of(cases, ranks, threads):
    # The largest chunk of sweep_journal_distributed.cpp: clamp(cases / (ranks * threads * 32),
    # 1, 256) cases per thread.
    return max(1, min(256, cases // (ranks * threads * 32)))


def makespan(times, ranks, threads, service):
    """Completion time of the whole batch under the work queue.

    As sweep_journal_distributed.cpp runs it: chunks shrink near the end of the queue (at most
    the remaining cases over 2 T per thread, T the threads of the job); rank 0's compute thread
    takes its chunks directly; a remote rank asks for two chunks at the start and, each time it
    finishes one, sends it back with a request for the next, so that the answer (served after
    the earlier requests, `service` seconds each) arrives while it computes the chunk in hand;
    once fewer than 2 T cases are left, a rank that still holds a chunk gets no other.
    """
    cases = len(times)
    total_threads = ranks * threads
    largest = chunk_of(cases, ranks, threads)
    nxt = 0

    def take():
        nonlocal nxt
        if nxt >= cases:
            return None
        per_thread = max(1, min(largest, (cases - nxt) // (2 * total_threads)))
        begin = nxt
        nxt = min(cases, nxt + per_thread * threads)
        return sum(times[begin:nxt]) / threads

    rank0_free = 0.0  # rank 0's MPI thread: requests are served one after the other
    events = []  # (time, order, kind, rank): kind "free" (finished a chunk) or "answer"
    order = 0
    in_hand = [[] for _ in range(ranks)]
    busy = [False] * ranks
    end = 0.0

    def push(t, kind, r):
        nonlocal order
        heapq.heappush(events, (t, order, kind, r))
        order += 1

    def serve(t, r, wanted):
        nonlocal rank0_free
        rank0_free = max(t, rank0_free) + service
        push(rank0_free, ("answer", wanted), r)

    def start(t, r):
        nonlocal end
        if in_hand[r] and not busy[r]:
            work = in_hand[r].pop(0)
            busy[r] = True
            end = max(end, t + work)
            push(t + work, ("free", 0), r)

    push(0.0, ("free", 0), 0)
    for r in range(1, ranks):
        serve(0.0, r, 2)
    while events:
        t, _, (kind, wanted), r = heapq.heappop(events)
        if kind == "answer":
            for _ in range(wanted):
                # Near the end (fewer than 2 T cases left) a rank that holds a chunk gets none.
                if (busy[r] or in_hand[r]) and cases - nxt < 2 * total_threads:
                    break
                work = take()
                if work is not None:
                    in_hand[r].append(work)
            start(t, r)
            continue
        busy[r] = False
        if r == 0:
            work = take()
            if work is not None:
                in_hand[0].append(work)
        else:
            serve(t, r, 1)
        start(t, r)
    return end


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    measured = []
    with open(sys.argv[1]) as f:
        for row in csv.DictReader(f):
            measured.append(float(row["seconds"]))
    service = float(sys.argv[2]) if len(sys.argv) > 2 else 100e-6
    bytes_per_case = float(sys.argv[3]) if len(sys.argv) > 3 else 400.0
    setup = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
    mean = sum(measured) / len(measured)
    rng = random.Random(1)
    workloads = [
        ("the shipped example (216 cases of its own distribution)", 216, mean),
        ("20 000 such cases", 20000, mean),
        ("20 000 humanoid cases of 10 s at RTF 10 (mean 1 s, same spread)", 20000, 1.0),
    ]
    print(f"measured: {len(measured)} cases, mean {mean:.4g} s, largest {max(measured):.4g} s;"
          f" rank-0 service {service * 1e6:.0f} us per request; {bytes_per_case:.0f} B per case;"
          f" setup {setup * 1e6:.0f} us per case on every rank")
    for name, cases, target_mean in workloads:
        scale = target_mean / mean
        times = [rng.choice(measured) * scale for _ in range(cases)]
        total = sum(times)
        print(f"\n{name}: {total / 3600:.3g} CPU-hours")
        print("  ranks  threads  makespan [s]  efficiency  journal [kB/s]")
        best = 1
        n = 1
        while n <= 1024:
            span = makespan(times, n, 1, service) + cases * setup
            eff = total / (n * span)
            rate = cases * bytes_per_case / span / 1e3
            print(f"  {n:5d}  {1:7d}  {span:12.4g}  {eff:10.3f}  {rate:14.4g}")
            if eff >= 0.9:
                best = n
            n *= 2
        print(f"  largest N with efficiency >= 0.9: {best}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
