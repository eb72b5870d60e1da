// The Maros-Meszaros plain-text reader and writer.

#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "constructed_qp.hpp"
#include "odilab/controller/qp/text_format.hpp"
#include "odilab/core/error.hpp"

namespace odilab::controller::qp {
namespace {

constexpr const char* kHs21 = R"(# HS21  min 0.5 x^T P x + q^T x + r
n 2 m 2 opt_cost -99.96
P
0.02 0
0 2
q
0 0
r
-100
C
10 -1
1 1
l
10 3
u
inf 3
lb
2 -50
ub
50 inf
)";

TEST(QpTextFormat, ReadsBlocksSplitsEqualitiesAndInfinities) {
  std::istringstream in(kHs21);
  const TextProblem t = read_text_problem(in, "hs21.txt");
  EXPECT_EQ(t.name, "HS21");
  ASSERT_TRUE(t.reference_cost.has_value());
  EXPECT_EQ(*t.reference_cost, -99.96);
  EXPECT_EQ(t.cost_offset, -100.0);
  const Problem& p = t.problem;
  EXPECT_EQ(p.num_variables(), 2);
  EXPECT_EQ(p.num_equalities(), 1);
  EXPECT_EQ(p.num_rows(), 1);
  EXPECT_EQ(p.H(0, 0), 0.02);
  EXPECT_EQ(p.A_eq(0, 1), 1.0);
  EXPECT_EQ(p.b_eq(0), 3.0);
  EXPECT_EQ(p.C(0, 0), 10.0);
  EXPECT_EQ(p.u(0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(p.ub(1), std::numeric_limits<double>::infinity());
  EXPECT_EQ(validate(p), "");
}

TEST(QpTextFormat, WriteThenReadGivesTheSameProblem) {
  testing::ConstructionOptions o;
  o.n = 9;
  o.n_eq = 2;
  o.n_rows = 7;
  const Problem p = testing::construct_qp(o, 11).problem;
  std::stringstream text;
  write_text_problem(text, p, "DUMP", 1.5, 2.25);
  const TextProblem t = read_text_problem(text, "dump.txt");
  EXPECT_EQ(t.name, "DUMP");
  EXPECT_EQ(t.cost_offset, 1.5);
  EXPECT_EQ(t.reference_cost, 2.25);
  EXPECT_EQ(t.problem.H, p.H);
  EXPECT_EQ(t.problem.g, p.g);
  EXPECT_EQ(t.problem.A_eq, p.A_eq);
  EXPECT_EQ(t.problem.b_eq, p.b_eq);
  EXPECT_EQ(t.problem.C, p.C);
  EXPECT_EQ(t.problem.l, p.l);
  EXPECT_EQ(t.problem.u, p.u);
  EXPECT_EQ(t.problem.lb, p.lb);
  EXPECT_EQ(t.problem.ub, p.ub);
}

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    read_text_problem(in, "bad.txt");
  } catch (const core::InvalidInput& e) {
    return e.what();
  }
  return "no error";
}

TEST(QpTextFormat, MalformedFilesNameTheLine) {
  std::string text = kHs21;
  EXPECT_EQ(error_of(std::string(text).replace(text.find("0.02"), 4, "abc")),
            "invalid bad.txt line 4 = 'abc': allowed a number (entry (0,0) of block P, 2 x 2)");
  EXPECT_EQ(error_of(std::string(text).replace(text.find("\nq\n"), 3, "\nQ\n")),
            "invalid bad.txt line 6 = 'Q': allowed keyword 'q'");
  EXPECT_EQ(error_of(std::string(text).replace(text.find("10 -1"), 5, "inf -1")),
            "invalid bad.txt line 11 = 'inf': allowed a finite number (entry (0,0) of block C, "
            "2 x 2)");
  EXPECT_EQ(error_of(text.substr(0, text.find("ub"))),
            "invalid bad.txt line 18 = 'end of file': allowed keyword 'ub'");
  EXPECT_EQ(error_of(text + "7\n"),
            "invalid bad.txt line 21 = '7': allowed end of file after block ub");
  EXPECT_EQ(error_of("n -2 m 0\n"),
            "invalid bad.txt line 1 = '-2': allowed a nonnegative integer after 'n'");
  EXPECT_THROW(read_text_problem_file("/nonexistent/qp.txt"), core::InvalidInput);
}

// Found by fuzzing (tests/fuzz/corpus/qp_text/huge_count): a short file with a huge n made the
// reader allocate n x n doubles before reading them (std::bad_alloc, or an ASan abort).
TEST(QpTextFormat, HugeCountsInAShortFileFailAtTheEndOfTheFile) {
  EXPECT_EQ(error_of("n 888884814 m 2\nP\n0.02 0\n"),
            "invalid bad.txt line 3 = 'end of file': allowed a number (entry (0,2) of block P, "
            "888884814 x 888884814)");
  EXPECT_EQ(error_of("n 3 m 2147483647\nP\n1 0 0\n0 1 0\n0 0 1\nq\n0 0 0\nr\n0\nC\n1 2\n"),
            "invalid bad.txt line 11 = 'end of file': allowed a number (entry (0,2) of block C, "
            "2147483647 x 3)");
  // Found by fuzzing (corpus/qp_text/huge_m_no_columns): n = 0 and a huge m looped over the
  // m empty rows of C.
  EXPECT_EQ(error_of("n 0 m 888888880\nP\nq\nr\n0\nC\nl\n"),
            "invalid bad.txt line 7 = 'end of file': allowed a number (entry (0,0) of block l, "
            "1 x 888888880)");
}

}  // namespace
}  // namespace odilab::controller::qp
