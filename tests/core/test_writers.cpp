#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/json_writer.hpp"

namespace odilab::core {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Writers : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("odilab_writers_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Writers, CsvRoundTripsDoublesAndCommitsAtomically) {
  const fs::path path = dir_ / "a.csv";
  {
    CsvWriter w(path, {"t_s", "h_m", "viable", "method"});
    w.write_row({0.1, 1.0 / 3.0, true, "closed_form"});
    w.write_row({2, -1e-300, false, "numerical"});
    EXPECT_FALSE(fs::exists(path)) << "visible before commit";
    EXPECT_TRUE(fs::exists(dir_ / "a.csv.tmp"));
    w.commit();
  }
  EXPECT_FALSE(fs::exists(dir_ / "a.csv.tmp"));
  const std::string text = read(path);
  EXPECT_EQ(text,
            "t_s,h_m,viable,method\n0.1,0.3333333333333333,1,closed_form\n2,-1e-300,0,numerical\n");
  EXPECT_EQ(std::stod("0.3333333333333333"), 1.0 / 3.0);
}

TEST_F(Writers, UncommittedFileLeavesNothing) {
  const fs::path path = dir_ / "b.csv";
  {
    CsvWriter w(path, {"x_m"});
    w.write_row({1.0});
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(dir_ / "b.csv.tmp"));
}

TEST_F(Writers, WrongRowWidthAndBadPaths) {
  CsvWriter w(dir_ / "c.csv", {"a", "b"});
  EXPECT_THROW(w.write_row({1.0}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(dir_ / "missing" / "d.csv", {"a"}), InvalidInput);
  EXPECT_THROW(CsvWriter(dir_, {"a"}), InvalidInput);
  EXPECT_THROW(CsvWriter(dir_ / "e.csv", {"a,b"}), InvalidInput);
}

TEST_F(Writers, JsonIsWrittenAndRejectsNonFinite) {
  const fs::path path = dir_ / "s.json";
  write_json_file(path, {{"kp", 2.5}, {"viable", true}, {"none", json_number(std::nan(""))}});
  const auto back = nlohmann::json::parse(read(path));
  EXPECT_EQ(back["kp"].get<double>(), 2.5);
  EXPECT_TRUE(back["none"].is_null());
  EXPECT_THROW(write_json_file(dir_ / "t.json", {{"x", INFINITY}}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_ / "t.json"));
  EXPECT_FALSE(fs::exists(dir_ / "t.json.tmp"));
}

TEST_F(Writers, EnsureDirectory) {
  EXPECT_NO_THROW(ensure_directory(dir_ / "x" / "y"));
  EXPECT_TRUE(fs::is_directory(dir_ / "x" / "y"));
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THROW(ensure_directory(dir_ / "file"), InvalidInput);
}

}  // namespace
}  // namespace odilab::core
