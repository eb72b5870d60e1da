// The progress bar against the line its header documents:
// `label [#####.....]  42% 4200/10000 1.2e+04/s 0:05 left`, 30 cells, redrawn at most every
// 200 ms, the final state on finish() ending the line with the time elapsed.
//
// The expected lines are built with std::ostringstream: GCC 12 at -O3 gives a false
// -Wrestrict on `"literal" + std::string` (std::string's operator+), an error under -Werror.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/core/progress.hpp"

namespace odilab::core {
namespace {

/// A scratch file (not a terminal) and everything written to it.
class Capture {
 public:
  Capture() : file_(std::tmpfile()) {}
  ~Capture() {
    if (file_ != nullptr) {
      std::fclose(file_);
    }
  }
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;

  std::FILE* file() const { return file_; }
  std::string text() const {
    std::fflush(file_);
    std::rewind(file_);
    std::string out;
    for (int c = std::fgetc(file_); c != EOF; c = std::fgetc(file_)) {
      out.push_back(static_cast<char>(c));
    }
    return out;
  }

 private:
  std::FILE* file_;
};

/// `\rLABEL [#...#.....] PPP% DONE/TOTAL `: the part of a line that does not depend on time.
std::string head(const std::string& label, int filled, int percent, std::size_t done,
                 std::size_t total) {
  std::ostringstream s;
  s << '\r' << label << " [" << std::string(static_cast<std::size_t>(filled), '#')
    << std::string(static_cast<std::size_t>(30 - filled), '.') << "] ";
  s.width(3);
  s << percent;
  s << "% " << done << '/' << total << ' ';
  return s.str();
}

/// The timed tail of a line, `RATE/s M:SS WORD`, read back.
struct Tail {
  bool ok = false;
  double rate = -1.0;
  long minutes = -1;
  long seconds = -1;
  std::string word;  ///< "elapsed\n" or "left   "
};

Tail parse_tail(const std::string& tail) {
  Tail t;
  const std::size_t slash = tail.find("/s ");
  const std::size_t colon = tail.find(':');
  if (slash == std::string::npos || colon == std::string::npos || colon < slash ||
      colon + 3 > tail.size()) {
    return t;
  }
  const std::string rate = tail.substr(0, slash);
  char* end = nullptr;
  t.rate = std::strtod(rate.c_str(), &end);
  const std::string minutes = tail.substr(slash + 3, colon - slash - 3);
  const std::string seconds = tail.substr(colon + 1, 2);
  if (rate.empty() || end != rate.c_str() + rate.size() || minutes.empty() ||
      minutes.find_first_not_of("0123456789") != std::string::npos ||
      seconds.find_first_not_of("0123456789") != std::string::npos) {
    return t;
  }
  t.minutes = std::stol(minutes);
  t.seconds = std::stol(seconds);
  if (colon + 3 < tail.size() && tail[colon + 3] == ' ') {
    t.word = tail.substr(colon + 4);
  }
  t.ok = true;
  return t;
}

/// The last draw of `text` (from its last '\r').
std::string last_draw(const std::string& text) {
  const std::size_t at = text.rfind('\r');
  return at == std::string::npos ? std::string() : text.substr(at);
}

TEST(ProgressMode, ParsesTheThreeNamesAndRejectsOthersNamingTheFlag) {
  EXPECT_EQ(parse_progress_mode("auto"), ProgressMode::Auto);
  EXPECT_EQ(parse_progress_mode("always"), ProgressMode::Always);
  EXPECT_EQ(parse_progress_mode("never"), ProgressMode::Never);
  try {
    parse_progress_mode("sometimes", "--progress");
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "--progress");
    EXPECT_EQ(e.value(), "'sometimes'");
    EXPECT_EQ(e.allowed(), "auto, always or never");
  }
  try {
    parse_progress_mode("Always");  // case matters
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "progress");
  }
}

TEST(ProgressBar, DrawsNothingWhenNeverOrWhenAutoIsNotOnATerminal) {
  Capture capture;
  ASSERT_NE(capture.file(), nullptr);
  {
    ProgressBar never("never", 4, ProgressMode::Never, capture.file());
    ProgressBar automatic("auto", 4, ProgressMode::Auto, capture.file());  // a file, not a tty
    EXPECT_FALSE(never.enabled());
    EXPECT_FALSE(automatic.enabled());
    never.advance(4);
    automatic.advance(3);
    never.finish();
    EXPECT_EQ(never.done(), 4U);
    EXPECT_EQ(automatic.done(), 3U);
  }
  EXPECT_EQ(capture.text(), "");
}

TEST(ProgressBar, AutoDrawsOnATerminal) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) {
    GTEST_SKIP() << "no pseudo-terminal here";
  }
  const char* name = ::ptsname(master);
  std::FILE* terminal = name == nullptr ? nullptr : std::fopen(name, "w");
  if (terminal == nullptr) {
    ::close(master);
    GTEST_SKIP() << "cannot open the pseudo-terminal";
  }
  {
    const ProgressBar automatic("tty", 1, ProgressMode::Auto, terminal);
    EXPECT_TRUE(automatic.enabled());
    const ProgressBar never("tty", 1, ProgressMode::Never, terminal);
    EXPECT_FALSE(never.enabled());
  }
  std::fclose(terminal);
  ::close(master);
}

TEST(ProgressBar, CountsFromTwoThreadsAndEndsWithOneFinalLine) {
  Capture capture;
  ASSERT_NE(capture.file(), nullptr);
  const auto start = std::chrono::steady_clock::now();
  {
    ProgressBar progress("sweep", 1000, ProgressMode::Always, capture.file());
    EXPECT_TRUE(progress.enabled());
    std::vector<std::thread> workers;
    workers.reserve(2);
    for (int w = 0; w < 2; ++w) {
      workers.emplace_back([&] {
        for (int i = 0; i < 500; ++i) {
          progress.advance();
        }
      });
    }
    for (auto& t : workers) {
      t.join();
    }
    EXPECT_EQ(progress.done(), 1000U);
    progress.finish();
    progress.finish();  // once only; the destructor does not draw again either
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string text = capture.text();
  EXPECT_EQ(text.find('\n'), text.size() - 1) << "one line only: " << text;
  const std::string line = last_draw(text);
  const std::string expected_head = head("sweep", 30, 100, 1000, 1000);
  ASSERT_EQ(line.compare(0, expected_head.size(), expected_head), 0) << text;
  const Tail tail = parse_tail(line.substr(expected_head.size()));
  ASSERT_TRUE(tail.ok) << line;
  EXPECT_EQ(tail.word, "elapsed\n") << line;
  // 1000 items in at most `elapsed` seconds: at least 1000 / elapsed per second (3 digits).
  EXPECT_GE(tail.rate, 0.995 * 1000.0 / elapsed) << line;
  // The bar's own clock started after ours and stopped before it: whole seconds, truncated.
  EXPECT_LE(static_cast<double>(tail.minutes * 60 + tail.seconds), elapsed) << line;
  EXPECT_LT(tail.seconds, 60);
}

TEST(ProgressBar, RedrawsAfter200MsWithTheFractionTheRateAndTheTimeLeft) {
  Capture capture;
  ASSERT_NE(capture.file(), nullptr);
  const auto start = std::chrono::steady_clock::now();
  ProgressBar progress("map", 10, ProgressMode::Always, capture.file());
  progress.advance(3);  // within 200 ms of the start: no draw yet
  EXPECT_EQ(capture.text(), "");
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  progress.advance(0);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // 3/10: 9 of 30 cells, " 30%", then the rate and the time left, the line kept open.
  const std::string text = capture.text();
  ASSERT_EQ(text.find('\r', 1), std::string::npos) << "one draw only: " << text;
  const std::string expected_head = head("map", 9, 30, 3, 10);
  ASSERT_EQ(text.compare(0, expected_head.size(), expected_head), 0) << text;
  const Tail tail = parse_tail(text.substr(expected_head.size()));
  ASSERT_TRUE(tail.ok) << text;
  EXPECT_EQ(tail.word, "left   ") << text;
  // 3 items in 0.25 s to `elapsed` s, rounded to 3 significant digits.
  EXPECT_LE(tail.rate, 1.005 * 3.0 / 0.25) << text;
  EXPECT_GE(tail.rate, 0.995 * 3.0 / elapsed) << text;
  // 7 left at that rate, whole seconds (truncated).
  const long left = tail.minutes * 60 + tail.seconds;
  EXPECT_LE(std::abs(static_cast<double>(left) - std::floor(7.0 / tail.rate)), 1.0) << text;
  EXPECT_LT(tail.seconds, 60);

  progress.advance(0);  // within 200 ms of the last draw: nothing new
  EXPECT_EQ(capture.text(), text);
  progress.advance(7);
  progress.finish();
  const std::string line = last_draw(capture.text());
  const std::string final_head = head("map", 30, 100, 10, 10);
  EXPECT_EQ(line.compare(0, final_head.size(), final_head), 0) << line;
  EXPECT_EQ(parse_tail(line.substr(final_head.size())).word, "elapsed\n") << line;
}

TEST(ProgressBar, CapsTheCountAtTheTotal) {
  Capture capture;
  ASSERT_NE(capture.file(), nullptr);
  {
    ProgressBar progress("over", 4, ProgressMode::Always, capture.file());
    progress.advance(6);
    EXPECT_EQ(progress.done(), 6U);  // counted as given, shown capped
  }
  const std::string line = last_draw(capture.text());
  const std::string expected_head = head("over", 30, 100, 4, 4);
  EXPECT_EQ(line.compare(0, expected_head.size(), expected_head), 0) << line;
}

TEST(ProgressBar, AnEmptyJobIsComplete) {
  Capture capture;
  ASSERT_NE(capture.file(), nullptr);
  { ProgressBar progress("empty", 0, ProgressMode::Always, capture.file()); }
  // Nothing done: a rate of 0 per second; drawn by the destructor at once: 0:00 elapsed.
  std::string expected = head("empty", 30, 100, 0, 0);
  expected.append("0/s 0:00 elapsed\n");
  EXPECT_EQ(capture.text(), expected);
}

}  // namespace
}  // namespace odilab::core
