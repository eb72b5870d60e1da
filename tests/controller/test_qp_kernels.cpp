// The QP solver's dense kernels (baseline and AVX2 builds) against Eigen's products, on
// shapes with and without remainders (rows not a multiple of 8, columns not of 4) and with
// a leading dimension larger than the row count.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../support/command_lines.hpp"
#include "dense_kernels.hpp"
#include "odilab/controller/qp/solver.hpp"

namespace odilab::controller::qp::kernels {
namespace {

std::vector<const Kernels*> builds() {
  std::vector<const Kernels*> all{&baseline()};
  if (avx2() != nullptr) {
    all.push_back(avx2());
  }
  return all;
}

struct Shape {
  int rows;
  int cols;
};

std::vector<Shape> shapes() {
  std::vector<Shape> all;
  for (int rows : {0, 1, 3, 7, 8, 9, 16, 23, 40, 41}) {
    for (int cols : {0, 1, 3, 4, 5, 8, 13, 40}) {
      all.push_back({rows, cols});
    }
  }
  return all;
}

// A random matrix stored with leading dimension rows + 3 (the block is its top rows).
Eigen::MatrixXd padded(int rows, int cols, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd m(rows + 3, cols);
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      m(i, j) = u(rng);
    }
  }
  return m;
}

Eigen::VectorXd random_vector(int size, std::mt19937_64& rng) {
  return padded(size, 1, rng).col(0).head(size);
}

int ld_of(const Eigen::MatrixXd& m) {
  return static_cast<int>(m.outerStride());
}

constexpr double kTolerance = 1e-13;

TEST(QpKernels, AvxBuildIsChosenWhenTheCpuHasIt) {
  const bool has_avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  EXPECT_EQ(avx2() != nullptr, has_avx2);
  EXPECT_EQ(&select(true), &baseline());
  EXPECT_EQ(&select(false), has_avx2 ? avx2() : &baseline());
  qp::Settings settings;
  const qp::Solver automatic(settings);
  settings.kernels = qp::Settings::Kernels::Baseline;
  const qp::Solver portable(settings);
  EXPECT_STREQ(automatic.kernels(), has_avx2 ? "avx2" : "baseline");
  EXPECT_STREQ(portable.kernels(), "baseline");
  if (!has_avx2) {
    GTEST_SKIP() << "this CPU has no AVX2 with FMA: only the baseline kernels were checked";
  }
}

TEST(QpKernels, TransposedMatrixVectorProduct) {
  std::mt19937_64 rng(1);
  for (const Kernels* k : builds()) {
    for (const Shape s : shapes()) {
      const Eigen::MatrixXd A = padded(s.rows, s.cols, rng);
      const Eigen::VectorXd x = random_vector(s.rows, rng);
      Eigen::VectorXd y = Eigen::VectorXd::Constant(s.cols + 1, 7.0);
      k->gemv_t(A.data(), ld_of(A), s.rows, s.cols, x.data(), y.data());
      const Eigen::VectorXd expected = A.topRows(s.rows).transpose() * x;
      EXPECT_LE((y.head(s.cols) - expected).lpNorm<Eigen::Infinity>(), kTolerance)
          << k->name << " " << s.rows << "x" << s.cols;
      EXPECT_EQ(y(s.cols), 7.0) << k->name << ": wrote past y";
    }
  }
}

TEST(QpKernels, MatrixVectorProductAdded) {
  std::mt19937_64 rng(2);
  for (const Kernels* k : builds()) {
    for (const Shape s : shapes()) {
      const Eigen::MatrixXd A = padded(s.rows, s.cols, rng);
      const Eigen::VectorXd x = random_vector(s.cols, rng);
      const Eigen::VectorXd y0 = random_vector(s.rows, rng);
      Eigen::VectorXd y = y0;
      k->gemv_add(A.data(), ld_of(A), s.rows, s.cols, x.data(), y.data());
      const Eigen::VectorXd expected = y0 + A.topRows(s.rows) * x;
      EXPECT_LE((y - expected).lpNorm<Eigen::Infinity>(), kTolerance)
          << k->name << " " << s.rows << "x" << s.cols;
    }
  }
}

TEST(QpKernels, RankOneUpdateLeavesTheRowsPastTheBlockAlone) {
  std::mt19937_64 rng(3);
  for (const Kernels* k : builds()) {
    for (const Shape s : shapes()) {
      const Eigen::MatrixXd A0 = padded(s.rows, s.cols, rng);
      const Eigen::VectorXd w = random_vector(s.rows, rng);
      const Eigen::VectorXd v = random_vector(s.cols, rng);
      Eigen::MatrixXd A = A0;
      k->rank1_sub(A.data(), ld_of(A), s.rows, s.cols, w.data(), v.data());
      Eigen::MatrixXd expected = A0;
      expected.topRows(s.rows) -= w * v.transpose();
      EXPECT_LE((A - expected).lpNorm<Eigen::Infinity>(), kTolerance)
          << k->name << " " << s.rows << "x" << s.cols;
    }
  }
}

TEST(QpKernels, BlockProductsOfWidthFour) {
  std::mt19937_64 rng(4);
  for (const Kernels* k : builds()) {
    for (const Shape s : shapes()) {
      const Eigen::MatrixXd A0 = padded(s.rows, s.cols, rng);
      const Eigen::MatrixXd V = padded(s.cols, kBlockWidth, rng);
      Eigen::MatrixXd W = Eigen::MatrixXd::Constant(s.rows + 2, kBlockWidth, 7.0);
      k->gemm_n4(A0.data(), ld_of(A0), s.rows, s.cols, V.data(), ld_of(V), W.data(), ld_of(W));
      const Eigen::MatrixXd expected_W = A0.topRows(s.rows) * V.topRows(s.cols);
      EXPECT_LE((W.topRows(s.rows) - expected_W).lpNorm<Eigen::Infinity>(), kTolerance)
          << k->name << " gemm_n4 " << s.rows << "x" << s.cols;
      EXPECT_TRUE((W.bottomRows(2).array() == 7.0).all()) << k->name << ": wrote past W";

      const Eigen::MatrixXd Wr = padded(s.rows, kBlockWidth, rng);
      Eigen::MatrixXd A = A0;
      k->gemm_t4_sub(A.data(), ld_of(A), s.rows, s.cols, Wr.data(), ld_of(Wr), V.data(), ld_of(V));
      Eigen::MatrixXd expected_A = A0;
      expected_A.topRows(s.rows) -= Wr.topRows(s.rows) * V.topRows(s.cols).transpose();
      EXPECT_LE((A - expected_A).lpNorm<Eigen::Infinity>(), kTolerance)
          << k->name << " gemm_t4_sub " << s.rows << "x" << s.cols;
    }
  }
}

// The AVX2 build must define nothing but its own kernels: an inline function of a shared
// header emitted there with AVX2 instructions could be the copy the linker keeps for the
// whole library, and a CPU without AVX2 would then crash in it.
TEST(QpKernels, AvxObjectDefinesOnlyItsKernels) {
  const std::string object = ODILAB_QP_AVX2_OBJECT;
  if (std::system("nm --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "nm is not available";
  }
  ASSERT_TRUE(std::filesystem::exists(object)) << object;
  const auto lines = odilab::test::command_lines("nm --defined-only -C " + object);
  ASSERT_TRUE(lines.has_value());
  std::vector<std::string> kernels;
  std::vector<std::string> offending;
  for (const std::string& text : *lines) {
    // "ADDRESS TYPE NAME": a lower-case type is a local symbol, which no other object sees.
    const std::size_t type_at = text.find(' ');
    if (type_at == std::string::npos || type_at + 3 > text.size()) {
      continue;
    }
    const char type = text[type_at + 1];
    const std::string name = text.substr(type_at + 3);
    if (!(type >= 'A' && type <= 'Z') && type != 'u') {
      continue;
    }
    (name.starts_with("odilab::controller::qp::kernels::avx2_build::") ? kernels : offending)
        .push_back(name);
  }
  EXPECT_EQ(kernels.size(), 5U);
  EXPECT_TRUE(offending.empty()) << offending.size() << " other global symbols, first "
                                 << offending.front();
}

}  // namespace
}  // namespace odilab::controller::qp::kernels
