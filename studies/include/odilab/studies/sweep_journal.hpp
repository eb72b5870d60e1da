#pragma once

/// @file
/// A resumable batch of numbered cases whose results are CSV lines, written in case order.
///
/// Folder layout (`NAME` is JournalSpec::name, e.g. "sweep"):
/// * `config.ini`          the batch's configuration, written first (JournalSpec::config_text);
/// * `NAME_state.json`     format, fingerprint, number of cases, cases done, complete flag;
/// * `NAME.csv.partial`    the journal: the header, then one complete line per finished case
///                         in case order (appended per chunk, flushed, fdatasync'd at most
///                         every 0.5 s);
/// * `NAME.csv`            the final file, renamed into place when every case is done (the
///                         journal is then removed).
///
/// A rerun on the same folder with the same fingerprint reads the journal, drops a trailing
/// incomplete line (a crash mid-write), checks that line k starts with case index k, and runs
/// only the remaining cases; rows depend only on the case index, so the final file is the same
/// bytes as an uninterrupted run with any number of threads.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "odilab/core/cancellation.hpp"
#include "odilab/core/progress.hpp"

namespace odilab::studies {

/// What identifies a batch and where it lives.
struct JournalSpec {
  std::filesystem::path dir;  ///< results folder (created if needed)
  std::string name = "sweep";
  std::string header;       ///< the CSV header line, ending with '\n'
  std::string fingerprint;  ///< identifies the batch; another one in `dir` is refused
  std::size_t cases = 0;
  std::string config_text;  ///< written to `config.ini` on the first run
};

struct JournalOptions {
  unsigned threads = 0;   ///< 0: all hardware threads
  std::size_t chunk = 0;  ///< cases per unit of work; 0: chosen from the number of cases
  core::ProgressMode progress = core::ProgressMode::Auto;
  /// Testing aid: behave as if interrupted once exactly this many cases (counted from the
  /// start of the batch, including resumed ones) are in the journal; 0 = never.
  std::size_t stop_after = 0;
  /// Polled between chunks (Ctrl-C); nullptr: core::interrupt_token().
  core::CancellationToken* cancel = nullptr;
};

struct JournalOutcome {
  std::size_t cases = 0;      ///< in the batch
  std::size_t resumed = 0;    ///< already in the journal when this run started
  std::size_t done = 0;       ///< in the journal (or the final file) when this run ended
  bool complete = false;      ///< NAME.csv written
  bool was_complete = false;  ///< the folder already held the finished batch; nothing ran
  std::filesystem::path csv;  ///< NAME.csv if complete, else the journal
  double wall_time_s = 0.0;   ///< of this run
};

/// Checks `spec.dir` before anything is written: throws core::InvalidInput naming `parameter`
/// if it is not a directory, or holds a batch with another fingerprint or an unreadable state.
void check_journal_folder(const JournalSpec& spec, const std::string& parameter = "--out");

/// Runs (or resumes) the batch: `rows(begin, end, out)` appends the complete CSV lines (each
/// ending with '\n') of cases begin .. end-1 to `out`, in order; it is called from worker
/// threads and each line must depend on nothing but its case index. Calls check_journal_folder()
/// first. On interruption (options.cancel or stop_after) returns with complete == false and the
/// journal holding a prefix of the cases.
JournalOutcome run_journal(const JournalSpec& spec,
                           const std::function<void(std::size_t, std::size_t, std::string&)>& rows,
                           const JournalOptions& options, const std::string& parameter = "--out");

/// 64-bit FNV-1a hash of `text` as 16 hex digits (fingerprints of configurations).
std::string fnv1a_hex(std::string_view text);

}  // namespace odilab::studies
