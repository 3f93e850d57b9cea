// Output files that are either whole or absent (docs/formats.md §8): every
// file the program writes goes to a temporary file beside its target, every
// write is checked (including the final flush, fsync and close), and the
// temporary replaces the target by rename(2) only when it is complete. On any
// failure the temporary is removed and the target is left as it was.
//
// Also here: the advisory lock that keeps two processes off one history, the
// check that an output is not one of the inputs, and bounded reading of input
// files (size limits, directories refused).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "formtune/models/errors.hpp"

namespace formtune::io {

/// A file written through a temporary beside it. Write through stream(),
/// then commit(). Destroyed uncommitted, the temporary is removed.
class AtomicFile {
 public:
  /// Creates the temporary; throws InputError if the directory cannot take
  /// it (missing, not writable). `what` names the file in messages
  /// ("trace file", "sweep table", …).
  explicit AtomicFile(std::filesystem::path target, std::string what = "output file");
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream();
  /// Pushes the buffered text to the file; throws RunFailure
  /// ("<target>: cannot write the <what>: <reason>") if a write failed.
  void flush();
  /// Makes the text so far the target (flush, fsync, rename) and keeps the
  /// file open for appending: what follows is appended to the target itself
  /// (the appending histories). A no-op once published.
  void publish();
  /// flush, fsync, close and rename (if not published yet). Throws RunFailure.
  void commit();
  /// Removes the temporary (a no-op once published or committed).
  void discard();

  const std::filesystem::path& target() const { return target_; }
  /// The temporary's path until commit (for a program that reads it first).
  const std::filesystem::path& temp_path() const { return temp_; }
  bool published() const { return published_; }

 private:
  class Buffer;
  [[noreturn]] void fail(const std::string& during, int error_number);
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::string what_;
  int fd_ = -1;
  bool published_ = false;
  std::unique_ptr<Buffer> buffer_;
  std::unique_ptr<std::ostream> stream_;
};

/// Writes a whole file atomically: `write` fills the stream, then commit().
void write_file_atomically(const std::filesystem::path& target, const std::string& what,
                           const std::function<void(std::ostream&)>& write);

/// An exclusive advisory lock (flock(2)) on `<target>.lock`, held while the
/// object lives and removed on release. Throws InputError (exit 2) when
/// another process holds it: "<target>: in use by another formtune process
/// (lock <target>.lock)". A lock file left by a killed process is not held
/// and is taken over.
class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& target);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  std::filesystem::path lock_path_;
  int fd_ = -1;
};

/// Whether something exists at `path`, and whether it is a regular file.
/// Never throw: a path the system refuses (too long, a component that is a
/// file, no permission) is reported as absent, so that the reader that
/// opens it next says what is wrong with one line (docs/formats.md §8).
bool path_exists(const std::filesystem::path& path) noexcept;
bool is_regular_file_at(const std::filesystem::path& path) noexcept;
/// Why `path` is not a file to read, for a message: "no such file", "a
/// directory" or "not a regular file (a device, FIFO or socket)".
std::string not_a_file_reason(const std::filesystem::path& path) noexcept;

/// Whether two paths name one file (same path after resolving "." and "..",
/// or the same existing file through links).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// Throws InputError if `output` names the same file as `input` (same path
/// after resolving "." and "..", or the same existing file through links):
/// "<output>: the <output_what> would overwrite the <input_what> <input>".
void refuse_same_file(const std::filesystem::path& output, const std::string& output_what,
                      const std::filesystem::path& input, const std::string& input_what);

/// The files of one command, by role: every output must be a file of its
/// own, neither an input nor another output. check() throws InputError for
/// the first clash, naming both roles:
///   "<output>: the <what> would overwrite the <input what> <input>; choose another path"
///   "<output>: the <what> and the <other what> would be one file; choose another path"
class FileRoles {
 public:
  void input(const std::filesystem::path& path, const std::string& what);
  /// Every path an InputRecorder saw (or a problem's list of files read).
  void inputs(const std::vector<std::string>& paths, const std::string& what);
  void output(const std::filesystem::path& path, const std::string& what);
  void check() const;

 private:
  struct Entry {
    std::filesystem::path path;
    std::string what;
  };
  std::vector<Entry> inputs_, outputs_;
};

/// While it lives, records the path of every file read_input_file reads on
/// this thread (the YAML, CSV and history readers all read through it), so
/// that the program knows which files a loader read: a tuning file's
/// scenarios, their robot and controller files. Recorders nest; each sees
/// every read made while it lives.
class InputRecorder {
 public:
  InputRecorder();
  ~InputRecorder();
  InputRecorder(const InputRecorder&) = delete;
  InputRecorder& operator=(const InputRecorder&) = delete;
  /// The files read so far, each once, in the order first read.
  const std::vector<std::string>& paths() const { return paths_; }
  /// Adds a path (read_input_file calls this on every live recorder).
  void record(const std::filesystem::path& path);

 private:
  std::vector<std::string> paths_;
};

/// Input size limits (docs/formats.md §8), in bytes.
inline constexpr std::uintmax_t kMaxYamlFileBytes =
    4u << 20;  ///< scenario, tuning, sweep, robot, controller files
inline constexpr std::uintmax_t kMaxCsvFileBytes = 256u << 20;      ///< identification logs
inline constexpr std::uintmax_t kMaxHistoryFileBytes = 256u << 20;  ///< tuning and sweep histories
inline constexpr std::uintmax_t kMaxWaypointFileBytes =
    1u << 30;  ///< waypoint paths (10^7 rows of 3 full-precision numbers fit)

/// The whole text of an input file. Throws InputError if it is missing, a
/// directory or another non-regular file, larger than `max_bytes`, or
/// cannot be read.
std::string read_input_file(const std::filesystem::path& path, std::uintmax_t max_bytes,
                            const std::string& what = "file");

/// A message made safe for one line of stderr (models/errors.hpp).
using formtune::one_line;

namespace testing {
/// Fault injection for tests: after `bytes` more bytes, every write of an
/// AtomicFile fails with ENOSPC (negative: never, the default).
void fail_writes_after(long long bytes);
}  // namespace testing

}  // namespace formtune::io
