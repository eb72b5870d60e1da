#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "odilab/core/parallel.hpp"

namespace odilab::core {
namespace {

TEST(ParallelForChunks, CoversEveryIndexOnceAndDeliversInOrder) {
  for (unsigned threads : {1U, 2U, 4U}) {
    const std::size_t n = 10'007;
    std::vector<int> hits(n, 0);
    std::vector<std::size_t> delivered;
    ParallelOptions options;
    options.threads = threads;
    options.chunk = 100;
    const std::size_t done = parallel_for_chunks(
        n,
        [&](std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i) {
            ++hits[i];
          }
        },
        [&](std::size_t b, std::size_t e) {
          delivered.push_back(b);
          EXPECT_EQ(e, std::min(n, b + 100));
        },
        options);
    EXPECT_EQ(done, n);
    EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }));
    ASSERT_EQ(delivered.size(), 101U);
    for (std::size_t k = 0; k < delivered.size(); ++k) {
      EXPECT_EQ(delivered[k], k * 100);
    }
  }
}

TEST(ParallelForChunks, CancellationKeepsAFinishedPrefix) {
  CancellationToken token;
  std::atomic<std::size_t> worked{0};
  std::size_t delivered_end = 0;
  ParallelOptions options;
  options.threads = 2;
  options.chunk = 10;
  options.cancel = &token;
  const std::size_t done = parallel_for_chunks(
      1000,
      [&](std::size_t b, std::size_t e) {
        if (worked.fetch_add(e - b) >= 200) {
          token.request();
        }
      },
      [&](std::size_t b, std::size_t e) {
        EXPECT_EQ(b, delivered_end);
        delivered_end = e;
      },
      options);
  EXPECT_EQ(done, delivered_end);
  EXPECT_GE(done, 10U);
  EXPECT_LT(done, 1000U);
}

TEST(ParallelForChunks, ExceptionsPropagate) {
  ParallelOptions options;
  options.threads = 2;
  options.chunk = 1;
  EXPECT_THROW(parallel_for_chunks(
                   100,
                   [](std::size_t b, std::size_t) {
                     if (b == 37) {
                       throw std::runtime_error("boom");
                     }
                   },
                   [](std::size_t, std::size_t) {}, options),
               std::runtime_error);
  EXPECT_EQ(parallel_for_chunks(
                0, [](std::size_t, std::size_t) {}, [](std::size_t, std::size_t) {}),
            0U);
}

}  // namespace
}  // namespace odilab::core
