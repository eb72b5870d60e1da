/// End-to-end checks of `odilab verify` (skipped when the executable has not been built).

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

const fs::path kOdilab = fs::path(ODILAB_BINARY_DIR) / "bin" / "odilab";

int run(const std::string& arguments) {
  const std::string command = kOdilab.string() + " " + arguments + " >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path fresh_dir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("odilab_test_verify_" + name);
  fs::remove_all(dir);
  return dir;
}

class VerifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kOdilab)) {
      GTEST_SKIP() << kOdilab << " not built";
    }
  }
};

TEST_F(VerifyCli, WritesCsvAndSummaryAndPassesRequireHold) {
  const fs::path out = fresh_dir("ok");
  ASSERT_EQ(run("verify --check linear --xi 0.7 1 2 --cases 6 --require-hold --progress never "
                "--out " +
                out.string()),
            0);
  ASSERT_TRUE(fs::exists(out / "verify.csv"));
  std::ifstream summary_file(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["checks"][0]["cases"], 18);
  EXPECT_GT(summary["checks"][0]["violations"].get<long>(), 0);  // xi = 0.7
  EXPECT_EQ(summary["must_hold_violations"], 0);
  EXPECT_TRUE(summary["passed"].get<bool>());
  std::ifstream csv(out / "verify.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("check,case,xi,", 0), 0U);
  fs::remove_all(out);
}

TEST_F(VerifyCli, RequireHoldFailsOnAViolationWhereTheLemmaMustHold) {
  // A zero tolerance turns the rounding of h - y (~1e-16 m) into violations at xi = 1.
  const fs::path out = fresh_dir("strict");
  EXPECT_EQ(run("verify --check linear --xi 1 --cases 12 --tolerance 0 --require-hold "
                "--progress never --out " +
                out.string()),
            1);
  EXPECT_EQ(run("verify --check linear --xi 1 --cases 12 --tolerance 0 --progress never --out " +
                out.string()),
            0);
  fs::remove_all(out);
}

TEST_F(VerifyCli, BadInputExitsWithTwoAndWritesNothing) {
  for (const char* bad : {"--check everything", "--xi 0", "--cases 0", "--dt 1", "--tolerance -1",
                          "--seed x", "--no-such-flag"}) {
    const fs::path out = fresh_dir("bad");
    EXPECT_EQ(run(std::string("verify ") + bad + " --out " + out.string()), 2) << bad;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

}  // namespace
