// Runs body(0) … body(n-1) on up to `threads` threads (the caller's among
// them), each index exactly once, in no particular order. The first
// exception a body throws stops handing out indices and is rethrown on the
// caller's thread once every thread has finished: an error reaches the
// caller as the error it is, never std::terminate. Bodies that write only
// their own slots give results independent of the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace formtune {

/// `threads` <= 0: std::thread::hardware_concurrency().
template <typename Body>
void parallel_for(int n, int threads, Body&& body) {
  if (n <= 0) return;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, n));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&]() {
    for (int i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
      }
    }
  };
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(threads - 1));
  try {
    for (int t = 1; t < threads; ++t) workers.emplace_back(work);
  } catch (...) {
    // No thread could be started (resources): the ones running and this one
    // do the work.
  }
  work();
  for (auto& w : workers) w.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace formtune
