// Callbacks that a C library calls (SUNDIALS' right-hand sides and error
// handler, NLopt's objective). An exception must not unwind through the C
// library's frames: they have no cleanup, so the library would be left
// mid-step holding whatever it had allocated (NLopt its optimizer), and C++
// does not promise that unwinding through C works at all. A CallbackGuard
// keeps the exception instead: the callback returns the library's failure
// code, the library returns, and the caller rethrows the very exception
// (same type, same message) once the C call is done. Internal to formtune.
#pragma once

#include <exception>
#include <utility>

namespace formtune::detail {

class CallbackGuard {
 public:
  /// f() inside a C library's callback; if f throws, the exception is kept
  /// (the first one, if the library calls back again) and `failure`, the
  /// library's error code, is returned instead.
  template <class F, class R>
  R guarded(F&& f, R failure) noexcept {
    try {
      return std::forward<F>(f)();
    } catch (...) {
      keep(std::current_exception());
      return failure;
    }
  }
  /// The same for a callback that returns nothing (an error handler).
  template <class F>
  void guarded(F&& f) noexcept {
    try {
      std::forward<F>(f)();
    } catch (...) {
      keep(std::current_exception());
    }
  }

  /// A callback threw since the last rethrow().
  bool failed() const noexcept { return static_cast<bool>(error_); }

  /// After the C call has returned: throws the kept exception, if any, and
  /// forgets it.
  void rethrow() {
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void keep(std::exception_ptr e) noexcept {
    if (!error_) error_ = std::move(e);
  }

  std::exception_ptr error_;
};

}  // namespace formtune::detail
