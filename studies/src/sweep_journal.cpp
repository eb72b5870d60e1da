#include "odilab/studies/sweep_journal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "odilab/core/atomic_file.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/core/parallel.hpp"

namespace odilab::studies {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "odilab-journal-1";

fs::path state_path(const JournalSpec& spec) {
  return spec.dir / (spec.name + "_state.json");
}
fs::path journal_path(const JournalSpec& spec) {
  return spec.dir / (spec.name + ".csv.partial");
}
fs::path final_path(const JournalSpec& spec) {
  return spec.dir / (spec.name + ".csv");
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// An append-only file descriptor: write() all bytes (retrying on EINTR), fdatasync() on
/// request.
class AppendFile {
 public:
  explicit AppendFile(const fs::path& path)
      : fd_(::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644)), path_(path) {
    if (fd_ < 0) {
      throw std::runtime_error(
          fmt::format("cannot open {} for appending: {}", path.string(), std::strerror(errno)));
    }
  }
  ~AppendFile() {
    if (fd_ >= 0) {
      ::close(fd_);
    }
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  void append(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
      if (n < 0) {
        if (errno == EINTR) {
          continue;
        }
        throw std::runtime_error(
            fmt::format("writing {} failed: {}", path_.string(), std::strerror(errno)));
      }
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  void sync() {
    if (::fdatasync(fd_) != 0 && errno != EINVAL) {
      throw std::runtime_error(
          fmt::format("syncing {} failed: {}", path_.string(), std::strerror(errno)));
    }
  }

 private:
  int fd_;
  fs::path path_;
};

void write_state(const JournalSpec& spec, std::size_t done, bool complete,
                 const std::string& parameter) {
  const nlohmann::json state = {{"format", kFormat},
                                {"fingerprint", spec.fingerprint},
                                {"cases", spec.cases},
                                {"cases_done", done},
                                {"complete", complete},
                                {"journal", journal_path(spec).filename().string()},
                                {"csv", final_path(spec).filename().string()}};
  core::write_json_file(state_path(spec), state, parameter);
}

[[noreturn]] void refuse(const JournalSpec& spec, const std::string& parameter,
                         const std::string& why) {
  throw core::InvalidInput(parameter, spec.dir.string(),
                           fmt::format("a new folder, or the folder of this same {} to resume it "
                                       "({}; choose another {} or delete the folder)",
                                       spec.name, why, parameter));
}

/// Reads the journal, truncates it after its last complete line and returns the number of
/// cases it holds (checking that line k starts with "k,").
std::size_t recover_journal(const JournalSpec& spec, const std::string& parameter) {
  const fs::path path = journal_path(spec);
  const std::string text = read_bytes(path);
  const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  if (keep == 0 && spec.header.compare(0, text.size(), text) == 0) {
    // Not even the header is complete: start the journal again.
    core::write_file_atomically(path, spec.header, parameter);
    return 0;
  }
  if (keep < spec.header.size() || text.compare(0, spec.header.size(), spec.header) != 0) {
    refuse(spec, parameter, fmt::format("{} has other columns", path.filename().string()));
  }
  if (keep < text.size()) {
    fs::resize_file(path, keep);
  }
  std::size_t count = 0;
  std::size_t pos = spec.header.size();
  while (pos < keep) {
    const std::size_t end = text.find('\n', pos);
    std::size_t index = 0;
    const auto [ptr, ec] = std::from_chars(text.data() + pos, text.data() + end, index);
    if (ec != std::errc() || ptr == text.data() + end || *ptr != ',' || index != count) {
      refuse(
          spec, parameter,
          fmt::format("line {} of {} is not case {}", count + 2, path.filename().string(), count));
    }
    ++count;
    pos = end + 1;
  }
  if (count > spec.cases) {
    refuse(spec, parameter,
           fmt::format("{} holds more cases than the configuration has", path.filename().string()));
  }
  return count;
}

}  // namespace

std::string fnv1a_hex(std::string_view text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : text) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

void check_journal_folder(const JournalSpec& spec, const std::string& parameter) {
  std::error_code ec;
  if (!fs::exists(spec.dir, ec)) {
    return;
  }
  if (!fs::is_directory(spec.dir, ec)) {
    throw core::InvalidInput(parameter, spec.dir.string(),
                             "a directory (the path exists and is a file)");
  }
  const fs::path state = state_path(spec);
  if (!fs::exists(state, ec)) {
    if (fs::exists(journal_path(spec), ec) || fs::exists(final_path(spec), ec)) {
      refuse(spec, parameter,
             fmt::format("it holds {} files but no {}", spec.name, state.filename().string()));
    }
    if (fs::exists(spec.dir / "config.ini", ec) &&
        read_bytes(spec.dir / "config.ini") != spec.config_text) {
      refuse(spec, parameter, "it holds another config.ini");
    }
    return;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_bytes(state));
  } catch (const nlohmann::json::exception&) {
    refuse(spec, parameter, fmt::format("{} is unreadable", state.filename().string()));
  }
  // Fields of the wrong type count as another configuration (json::value() would throw
  // json::type_error for them: a crash of the CLI instead of a refusal).
  const auto text_of = [&j](const char* key) {
    const auto it = j.find(key);
    return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  const auto cases = j.find("cases");
  if (!j.is_object() || text_of("format") != kFormat ||
      text_of("fingerprint") != spec.fingerprint || cases == j.end() ||
      !cases->is_number_unsigned() || cases->get<std::size_t>() != spec.cases) {
    refuse(spec, parameter, "it holds the results of another configuration");
  }
}

JournalOutcome run_journal(const JournalSpec& spec,
                           const std::function<void(std::size_t, std::size_t, std::string&)>& rows,
                           const JournalOptions& options, const std::string& parameter) {
  check_journal_folder(spec, parameter);
  const auto start = std::chrono::steady_clock::now();
  JournalOutcome outcome;
  outcome.cases = spec.cases;
  std::error_code ec;

  const bool has_state = fs::exists(state_path(spec), ec);
  if (has_state && fs::exists(final_path(spec), ec) && !fs::exists(journal_path(spec), ec)) {
    outcome.resumed = outcome.done = spec.cases;
    outcome.complete = outcome.was_complete = true;
    outcome.csv = final_path(spec);
    return outcome;
  }
  core::ensure_directory(spec.dir, parameter);
  if (!has_state) {
    core::write_file_atomically(spec.dir / "config.ini", spec.config_text, parameter);
    write_state(spec, 0, false, parameter);
  }
  std::size_t done = 0;
  if (fs::exists(journal_path(spec), ec)) {
    done = recover_journal(spec, parameter);
  } else {
    core::write_file_atomically(journal_path(spec), spec.header, parameter);
  }
  outcome.resumed = done;

  core::CancellationToken& cancel =
      options.cancel != nullptr ? *options.cancel : core::interrupt_token();
  if (options.stop_after != 0 && done >= options.stop_after && done < spec.cases) {
    cancel.request();
  }
  const std::size_t first = done;
  const std::size_t remaining = spec.cases - first;
  if (remaining > 0 && !cancel.requested()) {
    const unsigned threads = core::resolve_thread_count(options.threads);
    core::ParallelOptions parallel;
    parallel.threads = threads;
    parallel.chunk = options.chunk != 0
                         ? options.chunk
                         : std::clamp<std::size_t>(remaining / (std::size_t{threads} * 32), 1, 256);
    parallel.cancel = &cancel;
    core::ProgressBar progress(spec.name, remaining, options.progress);
    parallel.progress = &progress;

    AppendFile journal(journal_path(spec));
    const std::size_t chunks = (remaining + parallel.chunk - 1) / parallel.chunk;
    std::vector<std::string> lines(chunks);
    auto last_sync = std::chrono::steady_clock::now();
    bool stopped = false;
    core::parallel_for_chunks(
        remaining,
        [&](std::size_t begin, std::size_t end) {
          rows(first + begin, first + end, lines[begin / parallel.chunk]);
        },
        [&](std::size_t begin, std::size_t end) {
          std::string& out = lines[begin / parallel.chunk];
          if (stopped) {
            return;  // stop_after reached: keep exactly that many cases
          }
          if (options.stop_after != 0 && first + end >= options.stop_after) {
            std::size_t cut = 0;
            for (std::size_t k = first + begin; k < options.stop_after; ++k) {
              cut = out.find('\n', cut) + 1;
            }
            out.resize(cut);
            end = options.stop_after - first;
            stopped = true;
          }
          journal.append(out);
          std::string().swap(out);
          done = first + end;
          const auto now = std::chrono::steady_clock::now();
          if (now - last_sync > std::chrono::milliseconds(500)) {
            journal.sync();
            last_sync = now;
          }
          if (stopped && done < spec.cases) {
            cancel.request();
          }
        },
        parallel);
    journal.sync();
    progress.finish();
  }
  outcome.done = done;
  if (done == spec.cases) {
    // The journal now holds exactly the final file (synced above): renaming it is atomic.
    fs::rename(journal_path(spec), final_path(spec));
    write_state(spec, done, true, parameter);
    outcome.complete = true;
    outcome.csv = final_path(spec);
  } else {
    write_state(spec, done, false, parameter);
    outcome.csv = journal_path(spec);
  }
  outcome.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace odilab::studies
