// The journal of sweep_journal.hpp run by the processes of an MPI job (ProcessGroup): rank 0
// owns the folder and serves the remaining cases from a work queue, in chunks, to the other
// ranks on request and to its own compute thread; results come back as CSV text, are kept
// until every earlier case is in, and are appended in case order, so that the files are the
// same bytes as a single-process run. See docs/sweep.md, "MPI".
//
// Protocol (ProcessGroup messages; text payloads). Every request gets exactly one answer.
//   worker -> 0  kRequest  "BEGIN END THREADS WANT\n" + the CSV lines of cases BEGIN..END-1
//                          (the worker's last chunk; BEGIN = END on the first request, which
//                          wants 2 chunks: one to compute, one in hand; later ones want 1, or
//                          0 after a "stop"); "0 0 THREADS 0 1\n" when interrupted: it
//                          gives back the chunk it holds;
//   0 -> worker  kAssign   "B1 E1 [B2 E2]" (up to WANT chunks), "none" (cases remain but
//                          not for a rank that still holds one: fewer than 2 T are left, T
//                          the job's threads) or "stop" (none left);
//   worker -> 0  kFailure  "BEGIN END\n" + the exception's message (a case threw), answered
//                          by "stop";
//   every rank   broadcast "run FIRST" / "complete" / "refused" before the run, and
//                "DONE COMPLETE\nFAILURE" after it (rank 0's outcome).

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "journal_files.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/parallel.hpp"

namespace odilab::studies::detail {
namespace {

using Clock = std::chrono::steady_clock;
using Rows = std::function<void(std::size_t, std::size_t, std::string&)>;

/// The lines of cases [begin, end) on `threads` threads, in order.
std::string compute(const Rows& rows, std::size_t begin, std::size_t end, unsigned threads) {
  const std::size_t n = end - begin;
  core::ParallelOptions parallel;
  parallel.threads = threads;
  parallel.chunk = std::max<std::size_t>(1, n / (std::size_t{threads} * 4));
  const std::size_t pieces = (n + parallel.chunk - 1) / parallel.chunk;
  std::vector<std::string> parts(pieces);
  std::string out;
  core::parallel_for_chunks(
      n,
      [&](std::size_t b, std::size_t e) { rows(begin + b, begin + e, parts[b / parallel.chunk]); },
      [&](std::size_t b, std::size_t) {
        out += parts[b / parallel.chunk];
        std::string().swap(parts[b / parallel.chunk]);
      },
      parallel);
  return out;
}

/// Test hooks, `NAME=R:N`: true on rank R from its N-th chunk on. ODILAB_TEST_KILL_RANK makes
/// the rank kill itself (SIGKILL, as a node failure would) after computing that chunk, before
/// sending it; ODILAB_TEST_THROW_RANK makes that chunk throw, as a failing case would.
bool test_hook(const char* name, int rank, int chunk) {
  const char* hook = std::getenv(name);
  if (hook == nullptr) {
    return false;
  }
  int r = -1;
  int n = -1;
  if (std::sscanf(hook, "%d:%d", &r, &n) != 2) {  // NOLINT(cert-err34-c): a test hook
    return false;
  }
  return r == rank && chunk >= n;
}

/// The chunks of an assignment "B1 E1 [B2 E2]" (none for "stop" and "none").
std::vector<std::pair<std::size_t, std::size_t>> parse_assignment(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> chunks;
  std::istringstream in(text);
  std::size_t begin = 0;
  std::size_t end = 0;
  while (in >> begin >> end) {
    chunks.emplace_back(begin, end);
  }
  return chunks;
}

/// A rank other than 0. It keeps one chunk in hand beyond the one it computes: its first
/// request asks for two, and each later one (the lines of a finished chunk) for the next, so
/// that rank 0's answer arrives while the worker computes and rank 0 may poll slowly. Every
/// request gets exactly one answer (chunks, or "stop": none left). Interrupted (Ctrl-C,
/// SIGTERM), it finishes the chunk it computes and gives back the one in hand.
void worker(const Rows& rows, const JournalOptions& options, const ProcessGroup& group) {
  const unsigned threads = core::resolve_thread_count(options.threads);
  const core::CancellationToken& cancel =
      options.cancel != nullptr ? *options.cancel : core::interrupt_token();
  std::deque<std::pair<std::size_t, std::size_t>> queue;
  bool pending = true;  // a request waits for its answer
  bool stopped = false;
  const auto collect = [&] {
    std::string text;
    group.receive(MessageTag::kAssign, text, 0);
    pending = false;
    const auto chunks = parse_assignment(text);
    stopped = stopped || text == "stop";
    queue.insert(queue.end(), chunks.begin(), chunks.end());
  };
  group.send(0, MessageTag::kRequest, fmt::format("0 0 {} 2\n", threads));
  int chunks_done = 0;
  while (true) {
    if (queue.empty() && pending) {
      collect();
    }
    if (queue.empty()) {
      return;  // "stop" received and nothing left in hand
    }
    if (cancel.requested()) {
      if (pending) {
        collect();
      }
      group.send(0, MessageTag::kRequest, fmt::format("0 0 {} 0 1\n", threads));
      pending = true;
      collect();  // "stop"
      return;
    }
    const auto [begin, end] = queue.front();
    queue.pop_front();
    std::string lines;
    try {
      if (test_hook("ODILAB_TEST_THROW_RANK", group.rank(), chunks_done + 1)) {
        throw std::runtime_error("ODILAB_TEST_THROW_RANK");
      }
      lines = compute(rows, begin, end, threads);
    } catch (const std::exception& e) {
      if (pending) {
        collect();
      }
      group.send(0, MessageTag::kFailure, fmt::format("{} {}\n{}", begin, end, e.what()));
      pending = true;
      collect();  // "stop"
      return;
    }
    if (test_hook("ODILAB_TEST_KILL_RANK", group.rank(), ++chunks_done)) {
      std::raise(SIGKILL);
    }
    if (pending) {
      collect();  // usually arrived long ago
    }
    group.send(0, MessageTag::kRequest,
               fmt::format("{} {} {} {}\n", begin, end, threads, stopped ? 0 : 1) + lines);
    pending = true;
  }
}

/// Rank 0: the queue, its own compute thread and the journal.
struct Coordinator {
  Coordinator(const JournalSpec& s, const Rows& r, const JournalOptions& o, const std::string& p,
              const ProcessGroup& g)
      : spec(s), rows(r), options(o), parameter(p), group(g) {}

  const JournalSpec& spec;
  const Rows& rows;
  const JournalOptions& options;
  const std::string& parameter;
  const ProcessGroup& group;

  std::mutex mutex;
  std::size_t next = 0;  // the first case not yet assigned
  std::map<std::size_t, std::pair<std::size_t, std::string>> ready;  // begin -> (end, lines)
  bool stop_assigning = false;
  std::string failure;
  bool local_done = false;

  std::size_t largest_chunk = 1;  // cases per thread, set by run()

  /// Threads over all ranks (each rank is assumed to run as many as this one).
  std::size_t threads_of_job() const {
    return std::size_t{core::resolve_thread_count(options.threads)} *
           static_cast<std::size_t>(group.size());
  }

  /// Cases per thread of the chunks of a run of `cases`: --chunk, or clamp(cases / (32 T), 1,
  /// 256) for T threads over all ranks.
  std::size_t chunk_per_thread(std::size_t cases) const {
    if (options.chunk != 0) {
      return options.chunk;
    }
    return std::clamp<std::size_t>(cases / (threads_of_job() * 32), 1, 256);
  }

  /// Cases not yet assigned (0 once assignments stopped).
  std::size_t unassigned() {
    const std::lock_guard<std::mutex> lock(mutex);
    return stop_assigning ? 0 : spec.cases - std::min(next, spec.cases);
  }

  /// The next chunk for a rank with `threads` threads, or begin == end when there is none.
  /// Without --chunk the chunks shrink near the end of the queue (guided): at most the
  /// remaining cases over 2 T per thread, so that the ranks finish within about one case of
  /// each other instead of one whole chunk.
  std::pair<std::size_t, std::size_t> take(unsigned threads) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (stop_assigning || next >= spec.cases) {
      return {next, next};
    }
    std::size_t per_thread = largest_chunk;
    if (options.chunk == 0) {
      per_thread =
          std::clamp<std::size_t>((spec.cases - next) / (2 * threads_of_job()), 1, largest_chunk);
    }
    const std::size_t begin = next;
    next = std::min(spec.cases, next + per_thread * threads);
    return {begin, next};
  }

  void fail(std::size_t begin, std::size_t end, const std::string& what, int rank) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (failure.empty()) {
      failure =
          fmt::format("a case of {} .. {} (on rank {}) failed: {}", begin, end - 1, rank, what);
    }
    stop_assigning = true;
  }

  JournalOutcome run(std::size_t first) {
    const auto start = Clock::now();
    JournalOutcome outcome;
    outcome.cases = spec.cases;
    outcome.resumed = first;
    next = first;
    largest_chunk = chunk_per_thread(spec.cases - first);
    core::CancellationToken& cancel =
        options.cancel != nullptr ? *options.cancel : core::interrupt_token();
    const unsigned threads = core::resolve_thread_count(options.threads);

    std::thread local([&] {
      while (true) {
        const auto [begin, end] = take(threads);
        if (begin == end) {
          break;
        }
        try {
          std::string lines = compute(rows, begin, end, threads);
          const std::lock_guard<std::mutex> lock(mutex);
          ready[begin] = {end, std::move(lines)};
        } catch (const std::exception& e) {
          fail(begin, end, e.what(), 0);
        }
      }
      const std::lock_guard<std::mutex> lock(mutex);
      local_done = true;
    });

    AppendFile journal(journal_path(spec));
    core::ProgressBar progress(spec.name, spec.cases - first, options.progress, "cases");
    std::size_t appended = first;
    int remote = group.size() - 1;
    std::map<int, std::vector<std::pair<std::size_t, std::size_t>>> in_flight;  // per rank
    auto last_sync = Clock::now();
    std::optional<Clock::time_point> cancelled_at;
    constexpr std::chrono::microseconds kFirstIdleSleep{50};
    constexpr std::chrono::microseconds kLongestIdleSleep{2000};
    std::chrono::microseconds idle_sleep = kFirstIdleSleep;
    while (true) {
      if (cancel.requested() && !cancelled_at) {
        cancelled_at = Clock::now();
        const std::lock_guard<std::mutex> lock(mutex);
        stop_assigning = true;
        if (options.stop_after == 0 && !in_flight.empty()) {
          // Interrupted (Ctrl-C, or mpirun ending the job because a rank died): say now what
          // is running where, in case the job is killed before the answers come.
          std::string running;
          for (const auto& [rank, ranges] : in_flight) {
            for (const auto& [begin, end] : ranges) {
              running += fmt::format(" {}..{} on rank {};", begin, end - 1, rank);
            }
          }
          fmt::print(stderr, "odilab sweep: stopping; cases {} are in the journal, running:{}\n",
                     appended, running);
        }
      }
      bool busy = false;
      int from = 0;
      MessageTag tag{};
      while (group.probe(from, tag)) {
        busy = true;
        std::string message;
        group.receive(tag, message, from);
        const std::size_t newline = message.find('\n');
        std::size_t begin = 0;
        std::size_t end = 0;
        unsigned worker_threads = 1;
        unsigned wanted = 1;
        unsigned gives_back = 0;
        std::istringstream(message.substr(0, newline)) >> begin >> end >> worker_threads >>
            wanted >> gives_back;
        auto& ranges = in_flight[from];
        if (gives_back != 0) {
          ranges.clear();  // interrupted: the chunks it held will not be computed
        }
        if (tag == MessageTag::kFailure) {
          ranges.clear();
          fail(begin, end, message.substr(newline + 1), from);
          group.send(from, MessageTag::kAssign, "stop");
          --remote;
          continue;
        }
        if (begin < end) {
          std::erase(ranges, std::pair{begin, end});
          const std::lock_guard<std::mutex> lock(mutex);
          ready[begin] = {end, message.substr(newline + 1)};
        }
        std::string assignment;
        for (unsigned k = 0; k < std::min(wanted, 2U); ++k) {
          if (!ranges.empty() && unassigned() < 2 * threads_of_job()) {
            break;  // near the end: no chunk in hand that an idle rank could have computed
          }
          const auto [b, e] = take(std::max(1U, worker_threads));
          if (b == e) {
            break;
          }
          ranges.emplace_back(b, e);
          assignment += fmt::format("{}{} {}", assignment.empty() ? "" : " ", b, e);
        }
        if (assignment.empty()) {
          // "none": cases remain, for this rank once it has finished the one it holds.
          assignment = wanted > 0 && unassigned() > 0 ? "none" : "stop";
        }
        group.send(from, MessageTag::kAssign, assignment);
        if (assignment == "stop" && ranges.empty()) {
          --remote;  // nothing in hand and nothing more to come: this rank has finished
        }
      }
      // Append what is now contiguous.
      bool local_finished = false;
      {
        std::unique_lock<std::mutex> lock(mutex);
        while (!ready.empty() && ready.begin()->first == appended) {
          auto node = ready.extract(ready.begin());
          lock.unlock();
          std::string& lines = node.mapped().second;
          std::size_t end = node.mapped().first;
          if (options.stop_after != 0 && end >= options.stop_after &&
              appended < options.stop_after) {
            std::size_t cut = 0;
            for (std::size_t k = appended; k < options.stop_after; ++k) {
              cut = lines.find('\n', cut) + 1;
            }
            lines.resize(cut);
            end = options.stop_after;
            cancel.request();
          }
          journal.append(lines);
          progress.advance(end - appended);
          appended = end;
          busy = true;
          lock.lock();
          if (options.stop_after != 0 && appended >= options.stop_after) {
            stop_assigning = true;
            ready.clear();
          }
        }
        local_finished = local_done;
      }
      if (Clock::now() - last_sync > std::chrono::milliseconds(500)) {
        journal.sync();
        write_state(spec, appended, false, parameter);
        last_sync = Clock::now();
      }
      if (remote == 0 && local_finished) {
        break;
      }
      if (cancelled_at && Clock::now() - *cancelled_at > std::chrono::seconds(10)) {
        // A rank does not answer (it died): keep what is in the journal and end the job.
        journal.sync();
        finish_journal(spec, appended, parameter);
        fmt::print(stderr,
                   "odilab sweep: ranks stopped answering; the journal keeps cases 0..{}; rerun "
                   "the same command to resume\n",
                   appended);
        group.abort(1);
      }
      // Idle: poll again after a sleep that doubles from 50 us to 2 ms while nothing comes.
      // On bench/studies/sweep_ranks.sh's sweep (2 ranks, 9.2 s of cases) polling every 50 us
      // cost 1.6 s of CPU beyond the cases, a backoff to 400 us 0.5 s. A worker computes its
      // chunk in hand while its request waits (>= one case, >= 2 ms), so the wait costs it
      // nothing.
      if (busy) {
        idle_sleep = kFirstIdleSleep;
      } else {
        std::this_thread::sleep_for(idle_sleep);
        idle_sleep = std::min(2 * idle_sleep, kLongestIdleSleep);
      }
    }
    local.join();
    journal.sync();
    progress.finish();
    outcome.done = appended;
    outcome.csv = finish_journal(spec, appended, parameter);
    outcome.complete = appended == spec.cases;
    outcome.failure = failure;
    outcome.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return outcome;
  }
};

}  // namespace

JournalOutcome run_journal_distributed(const JournalSpec& spec, const Rows& rows,
                                       const JournalOptions& options, const std::string& parameter,
                                       const ProcessGroup& group) {
  const auto start = Clock::now();
  std::string state;
  std::size_t first = 0;
  if (group.rank() == 0) {
    try {
      bool complete = false;
      first = prepare_journal(spec, parameter, complete);
      state = complete ? "complete" : fmt::format("run {}", first);
    } catch (const core::InvalidInput&) {
      state = "refused";
      group.broadcast(state);
      throw;
    }
  }
  group.broadcast(state);
  if (state == "refused") {
    throw RemoteFailure(2);
  }
  JournalOutcome outcome;
  outcome.cases = spec.cases;
  if (state == "complete") {
    outcome.resumed = outcome.done = spec.cases;
    outcome.complete = outcome.was_complete = true;
    outcome.csv = final_path(spec);
    return outcome;
  }
  std::istringstream(state.substr(4)) >> first;
  if (group.rank() == 0) {
    Coordinator coordinator(spec, rows, options, parameter, group);
    outcome = coordinator.run(first);
  } else {
    worker(rows, options, group);
    outcome.resumed = first;
  }
  // Every rank reports rank 0's outcome.
  std::string result = fmt::format("{}\n{}\n{}\n{}", outcome.done, outcome.complete ? 1 : 0,
                                   outcome.csv.string(), outcome.failure);
  group.broadcast(result);
  std::istringstream lines(result);
  std::string done;
  std::string complete;
  std::string csv;
  std::getline(lines, done);
  std::getline(lines, complete);
  std::getline(lines, csv);
  outcome.done = std::stoull(done);
  outcome.complete = complete == "1";
  outcome.csv = csv;
  outcome.failure =
      result.substr(std::min(result.size(), done.size() + complete.size() + csv.size() + 3));
  outcome.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return outcome;
}

}  // namespace odilab::studies::detail
