// The worker pool (simulation/detail/parallel_for.hpp): a worker's exception
// reaches the caller's thread as itself, and every index runs once.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/parallel_for.hpp"

namespace formtune {
namespace {

TEST(ParallelFor, RethrowsTheFirstExceptionOnTheCallersThread) {
  for (int threads : {1, 2, 4}) {
    std::vector<int> done(100, 0);
    try {
      parallel_for(100, threads, [&](int i) {
        if (i == 37) throw InputError("job 37 failed");
        done[static_cast<std::size_t>(i)] = 1;
      });
      ADD_FAILURE() << "the exception was lost";
    } catch (const InputError& e) {  // the type it was thrown with
      EXPECT_STREQ(e.what(), "job 37 failed");
    }
  }
  std::vector<int> all(1000, 0);
  parallel_for(1000, 3, [&](int i) { all[static_cast<std::size_t>(i)] += 1; });
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), 1000);
}

}  // namespace
}  // namespace formtune
