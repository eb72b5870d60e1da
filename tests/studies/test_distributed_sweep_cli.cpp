// End to end: sweeps over a robot scenario, and sweeps on MPI ranks.
// * A scenario sweep's rows are the numbers `odilab study` gives for the same cases (two
//   writers of the same metrics), and the physics holds (the adaptive formulation keeps the
//   collision bound within 0.1 mm);
// * 1 and 2 threads, a stop and resume, and 2 MPI ranks (mpirun --oversubscribe) give the
//   same bytes, for the scalar sweeps and the scenario sweeps;
// * a rank killed mid-run (as a node failure would) leaves a journal that a rerun resumes to
//   the same bytes;
// * a config error under mpirun is one line from rank 0, exit 2, nothing written;
// * the parts of a Slurm job array (--part K/N) merge to the bytes of one run.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "scratch.hpp"
#include "study_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using odilab::studies::testing::CliRun;
using odilab::studies::testing::mpirun;
using odilab::studies::testing::odilab;
using odilab::studies::testing::odilab_binary;
using odilab::studies::testing::read_csv_table;
using odilab::studies::testing::read_text;
using odilab::studies::testing::run_command;
using odilab::studies::testing::run_shell;
using odilab::studies::testing::Scratch;
using odilab::studies::testing::shell_quote;

/// 2 formulations x 2 noise levels of arm_collision, 0.8 s each.
const char* kScenarioSweep = R"(# a scenario sweep
[scenario]
file = arm_collision
[set]
t_end = 0.8
[sweep]
formulation = adaptive, cbf
noise_sigma = 0, 1e-4
)";

/// 4 formulations x 25 seeds of the scalar loop with noise, 0.5 s each.
const char* kScalarSweep = R"(# a scalar sweep
[formulation]
xi = 1.2
phi_p = 12.5
phi_v = 12.5
h_d = 0.04
[run]
h0 = 0.1
h_target = -0.05
t_end = 0.5
[sensor]
noise_sigma = 1e-4
seed_mode = per-case
[sweep]
formulation = adaptive, damper, viability, cbf
seed = 1:25:25
)";

TEST(ScenarioSweep, RowsAreTheStudysNumbersAndThePhysicsHolds) {
  const Scratch dir;
  dir.write("s.ini", kScenarioSweep);
  const CliRun sweep =
      odilab({"sweep", "--config", "s.ini", "--out", "sweep", "--progress", "never"}, dir);
  ASSERT_EQ(sweep.code, 0) << sweep.err;
  const CliRun study = odilab(
      {"study", "arm_collision", "--set", "t_end=0.8", "--compare", "formulation=adaptive,cbf",
       "--compare", "noise_sigma=0,1e-4", "--progress", "never", "--out", "study"},
      dir);
  ASSERT_EQ(study.code, 0) << study.err;
  const auto rows = read_csv_table(dir / "sweep" / "sweep.csv");
  const auto table = read_csv_table(dir / "study" / "comparison.csv");
  ASSERT_EQ(rows.rows.size(), 4U);
  ASSERT_EQ(table.rows.size(), 4U);
  EXPECT_EQ(rows.rows[1][rows.col("formulation")], "adaptive");
  EXPECT_EQ(rows.rows[1][rows.col("noise_sigma")], "0.0001");  // as a range writes numbers
  // Every metric column of the sweep is a column of the study's comparison, with its value.
  std::size_t compared = 0;
  for (std::size_t c = 0; c < rows.header.size(); ++c) {
    const std::string& name = rows.header[c];
    if (!table.has(name) || name == "case") {
      continue;
    }
    ++compared;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(rows.rows[k][c], table.rows[k][table.col(name)]) << name << " case " << k;
    }
  }
  EXPECT_GE(compared, 15U);
  // The adaptive cases keep delta_min = 6 cm (within 0.1 mm without noise).
  EXPECT_GE(rows.num(0, rows.col("collision_min_value_m")), 0.06 - 1e-4);
  const std::string summary = read_text(dir / "sweep" / "summary.json");
  EXPECT_NE(summary.find("\"collision\""), std::string::npos);
  EXPECT_NE(summary.find("\"by\""), std::string::npos);
}

TEST(ScenarioSweep, ThreadsAndResumeGiveTheSameBytes) {
  const Scratch dir;
  dir.write("s.ini", kScenarioSweep);
  ASSERT_EQ(
      odilab({"sweep", "--config", "s.ini", "--out", "t1", "--threads", "1", "--progress", "never"},
             dir)
          .code,
      0);
  ASSERT_EQ(
      odilab({"sweep", "--config", "s.ini", "--out", "t2", "--threads", "2", "--progress", "never"},
             dir)
          .code,
      0);
  EXPECT_EQ(odilab({"sweep", "--config", "s.ini", "--out", "r", "--stop-after", "3", "--progress",
                    "never"},
                   dir)
                .code,
            130);
  EXPECT_EQ(read_csv_table(dir / "r" / "sweep.csv.partial").rows.size(), 3U);
  ASSERT_EQ(odilab({"sweep", "--config", "s.ini", "--out", "r", "--progress", "never"}, dir).code,
            0);
  const std::string reference = read_text(dir / "t1" / "sweep.csv");
  EXPECT_EQ(read_text(dir / "t2" / "sweep.csv"), reference);
  EXPECT_EQ(read_text(dir / "r" / "sweep.csv"), reference);
}

TEST(ScenarioSweep, BadKeysAreLocated) {
  const Scratch dir;
  dir.write("a.ini", "[scenario]\nfile = arm_collision\n[set]\nplant.bogus = 1\n");
  CliRun r = odilab({"sweep", "--config", "a.ini", "--out", "o"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown key 'bogus' in plant"), std::string::npos) << r.err;
  dir.write("b.ini", "[scenario]\nfile = arm_collision\n[sweep]\nalpha = 1, 2\n");
  r = odilab({"sweep", "--config", "b.ini", "--out", "o"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("[sweep] alpha (b.ini:4): alpha is not a parameter of adaptive"),
            std::string::npos)
      << r.err;
  dir.write("c.ini", "[scenario]\nseed_mode = common\n");
  r = odilab({"sweep", "--config", "c.ini", "--out", "o"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("[scenario] file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(SweepParts, PartsOfAJobArrayMergeToTheBytesOfOneRun) {
  // The Slurm job-array route: each task runs --part K/N into its own folder; --merge joins
  // them, in any order, into the files of a single run.
  const Scratch dir;
  dir.write("scalar.ini", kScalarSweep);
  dir.write("scenario.ini", kScenarioSweep);
  for (const char* config : {"scalar.ini", "scenario.ini"}) {
    SCOPED_TRACE(config);
    const std::string name(config);
    ASSERT_EQ(
        odilab({"sweep", "--config", config, "--out", name + ".one", "--progress", "never"}, dir)
            .code,
        0);
    for (const char* part : {"1/3", "2/3", "3/3"}) {
      const std::string folder = name + ".part" + std::string(1, part[0]);
      ASSERT_EQ(odilab({"sweep", "--config", config, "--part", part, "--out", folder, "--progress",
                        "never"},
                       dir)
                    .code,
                0);
      EXPECT_FALSE(fs::exists(dir / folder / "summary.json"));  // a part has no summary
    }
    const CliRun merged = odilab({"sweep", "--config", config, "--merge", name + ".part3",
                                  name + ".part1", name + ".part2", "--out", name + ".merged"},
                                 dir);
    ASSERT_EQ(merged.code, 0) << merged.err;
    EXPECT_EQ(read_text(dir / (name + ".merged") / "sweep.csv"),
              read_text(dir / (name + ".one") / "sweep.csv"));
    EXPECT_EQ(read_text(dir / (name + ".merged") / "summary.json"),
              read_text(dir / (name + ".one") / "summary.json"));
    // A missing part, or a part of another split, is refused with nothing written.
    const CliRun missing = odilab({"sweep", "--config", config, "--merge", name + ".part1",
                                   name + ".part2", "--out", name + ".bad"},
                                  dir);
    EXPECT_EQ(missing.code, 2);
    EXPECT_NE(missing.err.find("a part K/2 of this sweep"), std::string::npos) << missing.err;
    EXPECT_FALSE(fs::exists(dir / (name + ".bad")));
  }
}

class MpiSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    if (mpirun(2).empty()) {
      GTEST_SKIP() << "mpirun is not installed";
    }
  }
};

/// kScalarSweep with 4 x SEEDS cases of t_end seconds, written to DIR/NAME.
void write_scalar_sweep(const Scratch& dir, const std::string& name, const std::string& seeds,
                        const std::string& t_end) {
  std::string config = kScalarSweep;
  config.replace(config.find("seed = 1:25:25"), 14, "seed = " + seeds);
  config.replace(config.find("t_end = 0.5"), 11, "t_end = " + t_end);
  dir.write(name, config);
}

/// Resumes DIR/two with 2 ranks: it says it kept `kept` cases, and ends with the bytes of DIR/one.
void expect_resumes_to_the_bytes_of_one(const Scratch& dir, const std::string& config,
                                        std::size_t kept) {
  const CliRun resumed = run_command(
      mpirun(2),
      {"sweep", "--config", config, "--out", "two", "--threads", "1", "--progress", "never"}, dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find(std::to_string(kept) + " resumed"), std::string::npos) << resumed.out;
  EXPECT_EQ(read_text(dir / "two" / "sweep.csv"), read_text(dir / "one" / "sweep.csv"));
}

TEST_F(MpiSweep, TwoRanksGiveTheBytesOfOneProcess) {
  const Scratch dir;
  dir.write("scalar.ini", kScalarSweep);
  dir.write("scenario.ini", kScenarioSweep);
  for (const char* config : {"scalar.ini", "scenario.ini"}) {
    SCOPED_TRACE(config);
    const std::string name(config);
    ASSERT_EQ(odilab({"sweep", "--config", config, "--out", name + ".one", "--threads", "2",
                      "--progress", "never"},
                     dir)
                  .code,
              0);
    const CliRun two = run_command(mpirun(2),
                                   {"sweep", "--config", config, "--out", name + ".two",
                                    "--threads", "1", "--progress", "never"},
                                   dir);
    ASSERT_EQ(two.code, 0) << two.err;
    // The final line comes from rank 0 only.
    EXPECT_EQ(std::count(two.out.begin(), two.out.end(), '\n'), 1) << two.out;
    EXPECT_NE(two.out.find("on 2 ranks x 1 threads"), std::string::npos) << two.out;
    EXPECT_EQ(read_text(dir / (name + ".two") / "sweep.csv"),
              read_text(dir / (name + ".one") / "sweep.csv"));
    EXPECT_EQ(read_text(dir / (name + ".two") / "summary.json"),
              read_text(dir / (name + ".one") / "summary.json"));
  }
}

TEST_F(MpiSweep, MoreRanksThanCasesGiveTheBytesOfOneProcess) {
  // 4 ranks, 3 cases: a rank gets nothing, the others no chunk in hand near the end.
  const Scratch dir;
  std::string config = kScalarSweep;
  config.replace(config.find("formulation = adaptive, damper, viability, cbf"), 46,
                 "formulation = adaptive, damper, cbf");
  config.replace(config.find("seed = 1:25:25"), 14, "seed = 1");
  dir.write("few.ini", config);
  ASSERT_EQ(
      odilab({"sweep", "--config", "few.ini", "--out", "one", "--progress", "never"}, dir).code, 0);
  const CliRun four = run_command(
      mpirun(4),
      {"sweep", "--config", "few.ini", "--out", "four", "--threads", "1", "--progress", "never"},
      dir);
  ASSERT_EQ(four.code, 0) << four.err;
  EXPECT_NE(four.out.find("3 cases"), std::string::npos) << four.out;
  EXPECT_EQ(read_text(dir / "four" / "sweep.csv"), read_text(dir / "one" / "sweep.csv"));
}

TEST_F(MpiSweep, AKilledRankLeavesAJournalThatResumesToTheSameBytes) {
  const Scratch dir;
  // 4 x 500 cases of 5 s in chunks of 10: hundreds of chunks, so that rank 1 dies with cases
  // still to come even when it starts late on a loaded machine.
  write_scalar_sweep(dir, "big.ini", "1:500:500", "5");
  ASSERT_EQ(
      odilab({"sweep", "--config", "big.ini", "--out", "one", "--progress", "never"}, dir).code, 0);
  const CliRun killed = run_command(
      "ODILAB_TEST_KILL_RANK=1:2 " + mpirun(2, "-x ODILAB_TEST_KILL_RANK"),
      {"sweep", "--config", "big.ini", "--out", "two", "--threads", "1", "--progress", "never"},
      dir);
  EXPECT_NE(killed.code, 0);
  ASSERT_TRUE(fs::exists(dir / "two" / "sweep.csv.partial")) << killed.err;
  EXPECT_FALSE(fs::exists(dir / "two" / "sweep.csv"));
  const std::size_t kept = read_csv_table(dir / "two" / "sweep.csv.partial").rows.size();
  EXPECT_LT(kept, 2000U);
  // Rank 0 named what was running when the job was torn down.
  EXPECT_NE(killed.err.find("on rank 1"), std::string::npos) << killed.err;
  expect_resumes_to_the_bytes_of_one(dir, "big.ini", kept);
}

TEST_F(MpiSweep, ACaseThatThrowsIsNamedAndTheJournalKeepsEveryCaseBeforeIt) {
  const Scratch dir;
  dir.write("s.ini", kScalarSweep);
  ASSERT_EQ(odilab({"sweep", "--config", "s.ini", "--out", "one", "--progress", "never"}, dir).code,
            0);
  // Rank 1's second chunk throws while it holds the answer to its last request (the pipelined
  // worker must collect it before its failure is answered); one-case chunks: rank 0 keeps
  // taking work meanwhile.
  const CliRun failed =
      run_command("ODILAB_TEST_THROW_RANK=1:2 " + mpirun(2, "-x ODILAB_TEST_THROW_RANK"),
                  {"sweep", "--config", "s.ini", "--out", "two", "--threads", "1", "--chunk", "1",
                   "--progress", "never"},
                  dir);
  EXPECT_EQ(failed.code, 1) << failed.err;
  const std::string said = "(on rank 1) failed: ODILAB_TEST_THROW_RANK";
  const std::size_t at = failed.err.find(said);
  ASSERT_NE(at, std::string::npos) << failed.err;
  const std::size_t of = failed.err.rfind("a case of ", at);
  ASSERT_NE(of, std::string::npos) << failed.err;
  const std::size_t first_failed = std::stoul(failed.err.substr(of + 10));
  // Every case before the failed one is in the journal, as the one-process run wrote it.
  const std::string one = read_text(dir / "one" / "sweep.csv");
  const std::string kept = read_text(dir / "two" / "sweep.csv.partial");
  std::size_t end_of_kept = 0;
  for (std::size_t line = 0; line <= first_failed; ++line) {  // the header and the cases
    end_of_kept = one.find('\n', end_of_kept) + 1;
  }
  EXPECT_EQ(kept, one.substr(0, end_of_kept));
  expect_resumes_to_the_bytes_of_one(dir, "s.ini", first_failed);
}

TEST_F(MpiSweep, AnInterruptStopsEveryRankAndTheJournalResumesToTheSameBytes) {
  const Scratch dir;
  write_scalar_sweep(dir, "big.ini", "1:125:125", "600");  // 500 cases, 4 s
  ASSERT_EQ(
      odilab({"sweep", "--config", "big.ini", "--out", "one", "--progress", "never"}, dir).code, 0);
  // SIGTERM (what Ctrl-C is to odilab; a background job of a script ignores SIGINT) to mpirun,
  // which forwards it to both ranks, once the journal holds 20 cases.
  const std::string command =
      mpirun(2) + " " + shell_quote(odilab_binary().string()) +
      " sweep --config big.ini --out two --threads 1 --chunk 2 --progress never & job=$!; "
      "while [ \"$( (wc -l < two/sweep.csv.partial) 2>/dev/null || echo 0)\" -lt 21 ]; do "
      "sleep 0.05; done; kill -TERM $job; wait $job";
  const CliRun interrupted = run_shell(command, dir);
  // The ranks exit 130; mpirun, signalled itself, exits 1.
  EXPECT_NE(interrupted.code, 0) << interrupted.err;
  EXPECT_NE(interrupted.err.find("interrupted: kept"), std::string::npos) << interrupted.err;
  ASSERT_TRUE(fs::exists(dir / "two" / "sweep.csv.partial")) << interrupted.err;
  const std::size_t kept = read_csv_table(dir / "two" / "sweep.csv.partial").rows.size();
  EXPECT_GE(kept, 20U);
  EXPECT_LT(kept, 500U);
  expect_resumes_to_the_bytes_of_one(dir, "big.ini", kept);
}

TEST_F(MpiSweep, AConfigErrorIsOneLineFromRankZeroAndExitTwo) {
  const Scratch dir;
  dir.write("bad.ini", "[run]\nbogus = 1\n");
  const CliRun r = run_command(mpirun(2), {"sweep", "--config", "bad.ini", "--out", "o"}, dir);
  EXPECT_EQ(r.code, 2);
  std::size_t lines = 0;
  std::size_t at = 0;
  while ((at = r.err.find("odilab sweep:", at)) != std::string::npos) {
    ++lines;
    ++at;
  }
  EXPECT_EQ(lines, 1U) << r.err;
  EXPECT_NE(r.err.find("[run] bogus (bad.ini:2)"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

}  // namespace
