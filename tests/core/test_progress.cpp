// The progress bar against the line its header documents:
// `label [#####.....] 42% 4200/10000 1.2e+04/s 0:05 left`, 30 cells, redrawn at most every
// 200 ms, the final state on finish() ending the line.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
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
  ~Capture() { std::fclose(file_); }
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

std::string bar(int filled) {
  return "[" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(30 - filled), '.') + "]";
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
  }
}

TEST(ProgressBar, DrawsNothingUnlessAskedOrOnATerminal) {
  Capture capture;
  {
    ProgressBar never("never", 4, ProgressMode::Never, capture.file());
    ProgressBar automatic("auto", 4, ProgressMode::Auto, capture.file());  // a file, not a tty
    EXPECT_FALSE(never.enabled());
    EXPECT_FALSE(automatic.enabled());
    never.advance(4);
    automatic.advance(4);
    EXPECT_EQ(never.done(), 4U);
  }
  EXPECT_EQ(capture.text(), "");
}

TEST(ProgressBar, CountsFromTwoThreadsAndEndsWithOneFinalLine) {
  Capture capture;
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
  const std::string text = capture.text();
  const std::string final_line = "\rsweep " + bar(30) + " 100% 1000/1000 ";
  const std::size_t at = text.rfind('\r');
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_EQ(text.compare(at, final_line.size(), final_line), 0) << text;
  EXPECT_TRUE(text.ends_with(" elapsed\n")) << text;
  EXPECT_EQ(text.find('\n'), text.size() - 1) << "one line only: " << text;
}

TEST(ProgressBar, RedrawsAfter200MsWithTheFractionAndTheTimeLeft) {
  Capture capture;
  ProgressBar progress("map", 10, ProgressMode::Always, capture.file());
  progress.advance(3);  // within 200 ms of the start: no draw yet
  EXPECT_EQ(capture.text(), "");
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  progress.advance(0);
  // 3/10: 9 of 30 cells, " 30%", then the rate and the time left, the line kept open.
  const std::string text = capture.text();
  const std::string start = "\rmap " + bar(9) + "  30% 3/10 ";
  EXPECT_EQ(text.compare(0, start.size(), start), 0) << text;
  EXPECT_TRUE(text.ends_with(" left   ")) << text;
  progress.advance(7);
  progress.finish();
  EXPECT_NE(capture.text().find("\rmap " + bar(30) + " 100% 10/10 "), std::string::npos);
}

TEST(ProgressBar, AnEmptyJobIsComplete) {
  Capture capture;
  { ProgressBar progress("empty", 0, ProgressMode::Always, capture.file()); }
  const std::string text = capture.text();
  EXPECT_EQ(text.rfind("\rempty " + bar(30) + " 100% 0/0 ", 0), 0U) << text;
  EXPECT_TRUE(text.ends_with(" elapsed\n")) << text;
}

}  // namespace
}  // namespace odilab::core
