/// Bad input: exit code 2, exactly one line on stderr naming the flag, nothing on stdout, and
/// no output folder or file (not even a *.tmp one).

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace odilab::cli_test {
namespace {

struct BadCase {
  std::vector<std::string> args;  ///< "OUT" is replaced by a fresh, non-existing folder
  std::string names;              ///< text stderr must contain (the flag)
};

// A regular file used by the --out-under-a-file cases; "FILE" in args is replaced by it.
const std::vector<BadCase> kCases = {
    // gains
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "1.2", "--bogus", "1"}, "--bogus"},
    {{"gains", "--hd0", "-0.2", "--xi", "1.2", "--h0"}, "--h0"},  // missing value
    {{"gains", "--h0", "0.04", "--hd0", "-0.2"}, "--xi"},         // required flag missing
    {{"gains", "--h0", "nan", "--hd0", "-0.2", "--xi", "1.2"}, "--h0"},
    {{"gains", "--h0", "inf", "--hd0", "-0.2", "--xi", "1.2"}, "--h0"},
    {{"gains", "--h0", "0.04", "--hd0", "1e400", "--xi", "1.2"}, "--hd0"},
    {{"gains", "--h0", "", "--hd0", "-0.2", "--xi", "1.2"}, "--h0"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "0.7"}, "--xi"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "1.2", "--hd", "-0.01"}, "--hd"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "1.2", "--phi-p", "1", "--t-end", "-1"},
     "--t-end"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "1.2", "--format", "xml"}, "--format"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "1.2", "--phi-v", "-3"}, "--phi-v"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "1.2", "--kv-min", "-1"}, "--kv-min"},
    {{"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "0", "--allow-underdamped"}, "--xi"},
    // viable-map
    {{"viable-map", "--out", "OUT", "--h0", "1:2"}, "--h0"},
    {{"viable-map", "--out", "OUT", "--hd0", "1:2:0"}, "--hd0"},
    {{"viable-map", "--out", "OUT", "--xi", ""}, "--xi"},
    {{"viable-map", "--out", "OUT", "--xi", "nan"}, "--xi"},
    {{"viable-map", "--out", "OUT", "--xi", "0.9"}, "--xi"},
    {{"viable-map", "--out", "OUT", "--hd", "-0.04"}, "--hd"},
    {{"viable-map", "--out", "OUT", "--t-end", "-1"}, "--t-end"},
    {{"viable-map", "--out", "OUT", "--gains", "bogus"}, "--gains"},
    {{"viable-map", "--out", "OUT", "--gains", "adaptive", "--kp", "4"}, "--kp"},
    {{"viable-map", "--out", "OUT", "--gains", "fixed", "--kp", "4"}, "--kv"},
    {{"viable-map", "--out", "OUT", "--gains", "fixed", "--kp", "4", "--kv", "5", "--xi", "1"},
     "--xi"},
    {{"viable-map", "--out", "OUT", "--threads", "-1"}, "--threads"},
    {{"viable-map", "--out", "OUT", "--threads", "1.5"}, "--threads"},
    {{"viable-map", "--out", "OUT", "--progress", "sometimes"}, "--progress"},
    {{"viable-map", "--out", "OUT", "--integrator", "euler"}, "--integrator"},
    {{"viable-map", "--out", "OUT", "--rtol", "0"}, "--rtol"},
    {{"viable-map", "--out", "OUT", "--phi-p", "0:1:3log"}, "--phi-p"},
    {{"viable-map", "--out", "FILE/sub"}, "--out"},
    {{"viable-map", "--out", "OUT", "--unknown-flag"}, "--unknown-flag"},
    {{"viable-map", "--out", "OUT", "--format", "xml"}, "--format"},
    {{"viable-map", "--out", "OUT", "--h0"}, "--h0"},
    // portrait
    {{"portrait", "--out", "OUT", "--gains", "adaptive"}, "--gains"},
    {{"portrait", "--out", "OUT", "--dt", "0"}, "--dt"},
    {{"portrait", "--out", "OUT", "--t-end", "-2"}, "--t-end"},
    {{"portrait", "--out", "OUT", "--dt", "1e-9"}, "--dt"},  // 2e9 samples
    {{"portrait", "--out", "OUT", "--kp", "4"}, "--kp"},     // adaptive-at by default
    {{"portrait", "--out", "OUT", "--gains", "fixed", "--kp", "4", "--kv", "5", "--xi", "1.5"},
     "--xi"},
    {{"portrait", "--out", "OUT", "--gains", "fixed", "--kp", "-4", "--kv", "5"}, "--kp"},
    {{"portrait", "--out", "OUT", "--xi", "0.5"}, "--xi"},
    {{"portrait", "--out", "OUT", "--hd0", "1:2"}, "--hd0"},
    {{"portrait", "--out", "OUT", "--h0", "1e400"}, "--h0"},
    {{"portrait", "--out", "FILE/sub"}, "--out"},
    {{"portrait", "--out", "OUT", "--format", "xml"}, "--format"},
    // robot-info ("ARM": odilab's own arm; "CORPUS/": tests/plants/urdf/)
    {{"robot-info"}, "urdf"},
    {{"robot-info", "CORPUS/no_such_file.urdf"}, "no_such_file.urdf"},
    {{"robot-info", "CORPUS/xml_parse_error.urdf"}, "xml_parse_error.urdf"},
    {{"robot-info", "CORPUS/missing_inertial.urdf"}, "missing_inertial.urdf"},
    {{"robot-info", "CORPUS/zero_axis.urdf"}, "zero_axis.urdf"},
    {{"robot-info", "CORPUS/unknown_joint_type.urdf"}, "unknown_joint_type.urdf"},
    {{"robot-info", "CORPUS/closed_loop.urdf"}, "closed_loop.urdf"},
    {{"robot-info", "ARM", "--format", "yaml"}, "--format"},
    {{"robot-info", "ARM", "--bogus"}, "--bogus"},
    // simulate-plant
    {{"simulate-plant", "--out", "OUT"}, "urdf"},
    {{"simulate-plant", "CORPUS/negative_mass.urdf", "--out", "OUT"}, "negative_mass.urdf"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--servo", "velocity"}, "--servo"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--integrator", "euler"}, "--integrator"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--t-end", "-1"}, "--t-end"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--t-end", "nan"}, "--t-end"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--dt", "0"}, "--dt"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--dt", "1e-9", "--t-end", "100"}, "--t-end"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--rtol", "0"}, "--rtol"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--kp", "1,2,3"}, "--kp"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--kd", "-5"}, "--kd"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--q0", "0,0"}, "--q0"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--q0", "inf"}, "--q0"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--contacts", "glue"}, "--contacts"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--contacts", "weld"}, "--feet"},
    {{"simulate-plant", "ARM", "--out", "OUT", "--contacts", "weld", "--feet", "no_link"},
     "--feet"},
    {{"simulate-plant", "ARM", "--out", "FILE/sub"}, "--out"},
    // the executable
    {{"frobnicate"}, "frobnicate"},
};

TEST(CliBadInput, ExitTwoOneLineNamingTheFlagAndNoFiles) {
  ASSERT_GE(kCases.size(), 25u);
  for (const BadCase& c : kCases) {
    const TempDir dir;
    const fs::path out = dir / "out";
    const fs::path file = dir / "a_file";
    std::ofstream(file) << "not a folder\n";
    std::vector<std::string> args = c.args;
    std::string shown;
    for (auto& a : args) {
      if (a == "OUT") {
        a = out.string();
      } else if (a == "FILE/sub") {
        a = (file / "sub").string();
      } else if (a == "ARM") {
        a = (fs::path(ODILAB_SOURCE_DIR) / "plants/models/odilab_arm7.urdf").string();
      } else if (a.rfind("CORPUS/", 0) == 0) {
        a = (fs::path(ODILAB_SOURCE_DIR) / "tests/plants/urdf" / a.substr(7)).string();
      }
      shown.append(shown.empty() ? "" : " ").append(a.empty() ? std::string("''") : a);
    }
    SCOPED_TRACE(shown);
    const RunResult r = run_odilab(args, dir.path());
    ASSERT_TRUE(r.exited);
    EXPECT_EQ(r.code, 2) << r.err;
    const auto lines = split_lines(r.err);
    EXPECT_EQ(lines.size(), 1u) << r.err;
    EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos)
        << "stderr does not name " << c.names << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    // Nothing was created: not the folder, not results/ in the working folder, no *.tmp.
    EXPECT_FALSE(fs::exists(out));
    const auto entries = entries_under(dir.path());
    EXPECT_EQ(entries.size(), 1u) << "created " << (entries.size() > 1 ? entries[1].string() : "");
    EXPECT_TRUE(tmp_files_under(dir.path()).empty());
    EXPECT_EQ(read_text(file), "not a folder\n");
  }
}

TEST(CliBadInput, UnderdampedNeedsTheSwitch) {
  const TempDir dir;
  const RunResult r = run_odilab({"gains", "--h0", "0.04", "--hd0", "-0.2", "--xi", "0.7",
                                  "--allow-underdamped", "--format", "json"},
                                 dir.path());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["regime"], "underdamped");
  EXPECT_EQ(j["viable"], false);
}

}  // namespace
}  // namespace odilab::cli_test
