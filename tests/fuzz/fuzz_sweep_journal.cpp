// Fuzz target: the files a resumed sweep reads back (studies/sweep_journal.hpp): the state
// JSON and the CSV journal. Input: the state file, optionally followed by a line
// "--- journal ---" and the journal's bytes. The files are written into a scratch folder;
// check_journal_folder() must accept or refuse it with core::InvalidInput, and when a journal
// is given, run_journal() must resume it: keep the journal's complete lines (each checked to
// start with its case index) and compute the others.

#include <charconv>
#include <iterator>
#include <string>

#include "fuzz_support.hpp"
#include "odilab/core/cancellation.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/progress.hpp"
#include "odilab/studies/sweep_journal.hpp"

namespace {

constexpr std::string_view kSeparator = "\n--- journal ---\n";
constexpr std::size_t kCases = 5;

std::string rows_of(std::size_t begin, std::size_t end) {
  std::string out;
  for (std::size_t k = begin; k < end; ++k) {
    out += std::to_string(k) + "," + std::to_string(k * k) + "\n";
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  namespace studies = odilab::studies;
  using odilab::fuzz::require;
  const std::string_view text = odilab::fuzz::as_text(data, size);
  const std::size_t cut = text.find(kSeparator);
  const std::string_view state = text.substr(0, cut);

  studies::JournalSpec spec;
  spec.dir = odilab::fuzz::scratch_dir() / "journal";
  spec.name = "sweep";
  spec.header = "case,value\n";
  spec.fingerprint = "0123456789abcdef";
  spec.cases = kCases;
  spec.config_text = "[sweep]\nx = 0:1:5\n";
  std::error_code ignored;
  fs::remove_all(spec.dir, ignored);
  fs::create_directories(spec.dir);
  odilab::fuzz::write_file(spec.dir / "config.ini", spec.config_text);
  odilab::fuzz::write_file(spec.dir / "sweep_state.json", state);
  if (cut != std::string_view::npos) {
    odilab::fuzz::write_file(spec.dir / "sweep.csv.partial", text.substr(cut + kSeparator.size()));
  }
  try {
    studies::check_journal_folder(spec);
  } catch (const odilab::core::InvalidInput&) {
    return 0;
  }
  if (cut == std::string_view::npos) {
    return 0;
  }
  odilab::core::CancellationToken cancel;
  studies::JournalOptions options;
  options.threads = 1;
  options.progress = odilab::core::ProgressMode::Never;
  options.cancel = &cancel;
  try {
    const studies::JournalOutcome outcome = studies::run_journal(
        spec,
        [](std::size_t begin, std::size_t end, std::string& out) { out += rows_of(begin, end); },
        options);
    require(outcome.complete && outcome.done == kCases, "the resumed batch did not finish");
    std::ifstream in(spec.dir / "sweep.csv", std::ios::binary);
    const std::string csv((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // The documented contract: the header, then line k starting with case index k; the lines
    // resumed from the journal are kept as they are (only their index is checked), the rest
    // are the rows computed now.
    require(csv.starts_with(spec.header), "the resumed CSV lost its header");
    std::size_t pos = spec.header.size();
    for (std::size_t k = 0; k < kCases; ++k) {
      const std::size_t end = csv.find('\n', pos);
      require(end != std::string::npos, "the resumed CSV has too few lines");
      const std::string_view line = std::string_view(csv).substr(pos, end + 1 - pos);
      std::size_t index = kCases;
      const auto [ptr, ec] = std::from_chars(line.data(), line.data() + line.size(), index);
      require(ec == std::errc() && index == k && *ptr == ',', "line k of the CSV is not case k");
      require(k < outcome.resumed || line == rows_of(k, k + 1), "a recomputed row differs");
      pos = end + 1;
    }
    require(pos == csv.size(), "the resumed CSV has too many lines");
  } catch (const odilab::core::InvalidInput&) {
  }
  return 0;
}
