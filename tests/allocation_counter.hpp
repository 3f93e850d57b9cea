// Counts every global operator new of the test binary that includes it
// (include it in exactly one translation unit of that binary): the proof that
// a hot path allocates nothing (STYLE.md §11, Drake's LimitMalloc).
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace formtune::testing {
inline std::atomic<long> g_allocations{0};
inline long allocations() { return g_allocations.load(); }
/// While set, every operator new throws std::bad_alloc (a test of what an
/// allocation failure leaves behind).
inline std::atomic<bool> g_fail_allocations{false};
}  // namespace formtune::testing

void* operator new(std::size_t n) {
  if (formtune::testing::g_fail_allocations.load()) throw std::bad_alloc();
  ++formtune::testing::g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
// These operators pair malloc with free by construction; once they are
// inlined into a caller GCC 12 takes the pointer for operator new's own and
// warns that free does not match it (-Wmismatched-new-delete, a false positive).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
