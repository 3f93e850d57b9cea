// The two tiers of error (STYLE.md §5): exceptions for what a user gave us,
// assertions for our own invariants. Libraries throw; only the program prints
// and chooses the exit status.
#pragma once

#include <stdexcept>
#include <string>

namespace formtune {

/// Bad input: a file, a key or a value that breaks the contract (docs/formats.md §1, §4).
/// The message is one line naming the file, the key path (or line and column)
/// and what was expected. The program exits with status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that failed numerically (integrator failure, degenerate formation):
/// the message says when and why. The program exits with status 1.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace formtune
