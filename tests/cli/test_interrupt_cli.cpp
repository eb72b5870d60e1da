/// Ctrl-C during a long viable-map: exit code 130, a partial CSV of whole rows in grid order,
/// no viable_map.csv, and run.json saying so.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

#include "cli_test_support.hpp"

namespace odilab::cli_test {
namespace {

TEST(CliInterrupt, SigintKeepsAPartialMapOfWholeRows) {
  const TempDir dir;
  const fs::path out = dir / "map";
  // 250 000 nonlinear (numerical) points: many seconds of work on two cores.
  std::vector<std::string> args = {
      odilab_binary().string(), "viable-map", "--h0",  "-0.01:0.08:500", "--hd0",
      "-0.6:0.2:500",           "--progress", "never", "--out",          out.string()};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  const std::string out_file = (dir / "stdout").string();
  const std::string err_file = (dir / "stderr").string();

  // A finished map of an earlier run in the same folder must not survive next to the
  // partial one (it would look like this run's result).
  ASSERT_EQ(run_odilab({"viable-map", "--phi-p", "0", "--phi-v", "0", "--h0", "0.01", "--hd0",
                        "-0.1", "--out", out.string()},
                       dir.path())
                .code,
            0);
  ASSERT_TRUE(fs::exists(out / "viable_map.csv"));

  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int o = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0 || dup2(o, 1) < 0 || dup2(e, 2) < 0 || chdir(dir.path().c_str()) != 0) {
      _exit(127);
    }
    signal(SIGINT, SIG_DFL);
    execv(argv[0], argv.data());
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(err_file);
  EXPECT_NE(read_text(err_file).find("interrupted"), std::string::npos) << read_text(err_file);

  EXPECT_FALSE(fs::exists(out / "viable_map.csv"));
  ASSERT_TRUE(fs::exists(out / "viable_map.partial.csv"));
  EXPECT_TRUE(tmp_files_under(dir.path()).empty());

  // Whole rows only: every line has every column, the file ends with a newline.
  const std::string text = read_text(out / "viable_map.partial.csv");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const auto lines = split_lines(text);
  const std::size_t columns = split_fields(lines.front()).size();
  EXPECT_GE(columns, 11u);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    ASSERT_EQ(split_fields(lines[i]).size(), columns) << "line " << i << ": " << lines[i];
  }
  const Csv csv = read_csv(out / "viable_map.partial.csv");
  const std::size_t rows = csv.rows.size();
  EXPECT_LT(rows, 250000u);
  // The rows are the first ones of the grid (hd0 fastest), whatever thread computed them.
  for (std::size_t i = 0; i < rows; i += 997) {
    EXPECT_TRUE(
        near(csv.num(i, "hd0_mps"), -0.6 + 0.8 * static_cast<double>(i % 500) / 499.0, 0, 1e-14));
    const std::size_t h0_index = i / 500;
    EXPECT_TRUE(
        near(csv.num(i, "h0_m"), -0.01 + 0.09 * static_cast<double>(h0_index) / 499.0, 0, 1e-14));
  }

  const auto run = read_json(out / "run.json");
  EXPECT_EQ(run["interrupted"], true);
  EXPECT_EQ(run["points"].get<std::size_t>(), 250000u);
  EXPECT_EQ(run["points_done"].get<std::size_t>(), rows);
  EXPECT_EQ(run["csv"], "viable_map.partial.csv");

  // And a later finished run in the same folder removes the partial file.
  ASSERT_EQ(run_odilab({"viable-map", "--phi-p", "0", "--phi-v", "0", "--h0", "0.01", "--hd0",
                        "-0.1", "--out", out.string()},
                       dir.path())
                .code,
            0);
  EXPECT_TRUE(fs::exists(out / "viable_map.csv"));
  EXPECT_FALSE(fs::exists(out / "viable_map.partial.csv"));
}

}  // namespace
}  // namespace odilab::cli_test
