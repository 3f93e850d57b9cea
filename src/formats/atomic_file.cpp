#include "formtune/formats/atomic_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <streambuf>
#include <vector>

namespace formtune::io {

namespace {

std::atomic<long long> g_fault_budget{-1};

/// write(2) of the whole buffer, retried on EINTR and short writes; the
/// fault injection of testing::fail_writes_after applies here.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    long long budget = g_fault_budget.load();
    std::size_t chunk = size;
    if (budget >= 0) {
      if (budget == 0) return ENOSPC;
      chunk = std::min<std::size_t>(chunk, static_cast<std::size_t>(budget));
      g_fault_budget.store(budget - static_cast<long long>(chunk));
    }
    const ssize_t n = ::write(fd, data, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

std::string error_text(int error_number) { return std::strerror(error_number); }

}  // namespace

/// A stream buffer on a file descriptor that keeps the first write error;
/// after it every write fails (the stream goes bad) and nothing more reaches
/// the file.
class AtomicFile::Buffer : public std::streambuf {
 public:
  explicit Buffer(int fd) : fd_(fd), data_(1 << 16) {
    setp(data_.data(), data_.data() + data_.size());
  }
  int error() const { return error_; }
  bool push() {
    if (error_ == 0 && pptr() > pbase())
      error_ = write_all(fd_, pbase(), static_cast<std::size_t>(pptr() - pbase()));
    setp(data_.data(), data_.data() + data_.size());
    return error_ == 0;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!push()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return push() ? 0 : -1; }

 private:
  int fd_;
  std::vector<char> data_;
  int error_ = 0;
};

AtomicFile::AtomicFile(std::filesystem::path target, std::string what)
    : target_(std::move(target)), what_(std::move(what)) {
  std::error_code ec;
  if (std::filesystem::is_directory(target_, ec))
    throw InputError(target_.string() + ": is a directory, expected a path for the " + what_);
  // O_EXCL with our own suffix (not mkstemp) so that the umask decides the
  // final file's permissions as for any file the user creates.
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    temp_ =
        target_.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0)
    throw InputError(target_.string() + ": cannot write the " + what_ + " (" + error_text(errno) +
                     ")");
  buffer_ = std::make_unique<Buffer>(fd_);
  stream_ = std::make_unique<std::ostream>(buffer_.get());
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!published_ && !temp_.empty()) ::unlink(temp_.c_str());
}

std::ostream& AtomicFile::stream() { return *stream_; }

void AtomicFile::fail(const std::string& during, int error_number) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!published_) ::unlink(temp_.c_str());
  temp_.clear();
  throw RunFailure(
      target_.string() + ": cannot " + during + " the " + what_ + " (" + error_text(error_number) +
      ")" + (published_ ? "; its rows so far are kept" : "; the old file is left as it was"));
}

void AtomicFile::flush() {
  if (fd_ < 0) throw RunFailure(target_.string() + ": the " + what_ + " is closed");
  stream_->flush();
  if (!buffer_->push() || buffer_->error() != 0)
    fail("write", buffer_->error() ? buffer_->error() : EIO);
}

void AtomicFile::publish() {
  if (published_) return;
  flush();
  if (::fsync(fd_) != 0) fail("write", errno);
  if (::rename(temp_.c_str(), target_.c_str()) != 0) fail("replace", errno);
  published_ = true;
}

void AtomicFile::commit() {
  if (fd_ < 0) return;
  flush();
  if (::fsync(fd_) != 0) fail("write", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    fd_ = -1;
    if (!published_) ::unlink(temp_.c_str());
    temp_.clear();
    throw RunFailure(target_.string() + ": cannot write the " + what_ + " (" + error_text(errno) +
                     ")");
  }
  if (!published_) {
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
      const int e = errno;
      ::unlink(temp_.c_str());
      temp_.clear();
      throw RunFailure(target_.string() + ": cannot replace the " + what_ + " (" + error_text(e) +
                       ")");
    }
    published_ = true;
  }
}

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!published_ && !temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

void write_file_atomically(const std::filesystem::path& target, const std::string& what,
                           const std::function<void(std::ostream&)>& write) {
  AtomicFile file(target, what);
  write(file.stream());
  file.commit();
}

FileLock::FileLock(const std::filesystem::path& target) : lock_path_(target.string() + ".lock") {
  // The lock file is removed on release; a process that opened it just
  // before finds, once it holds the lock, that the path names another file
  // (or none) and tries again.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0)
      throw InputError(target.string() + ": cannot create the lock " + lock_path_.string() + " (" +
                       error_text(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      if (e == EWOULDBLOCK)
        throw InputError(target.string() + ": in use by another formtune process (lock " +
                         lock_path_.string() +
                         " is held); wait for it to end or choose another file");
      throw InputError(target.string() + ": cannot lock " + lock_path_.string() + " (" +
                       error_text(e) + ")");
    }
    struct stat held {
    }, named{};
    if (::fstat(fd_, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino)
      return;
    ::close(fd_);
    fd_ = -1;
  }
  throw InputError(target.string() + ": cannot take the lock " + lock_path_.string());
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  ::unlink(lock_path_.c_str());
  ::close(fd_);
}

bool path_exists(const std::filesystem::path& path) noexcept {
  std::error_code ec;
  return std::filesystem::exists(path, ec) && !ec;
}

bool is_regular_file_at(const std::filesystem::path& path) noexcept {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec) && !ec;
}

std::string not_a_file_reason(const std::filesystem::path& path) noexcept {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return "no such file";
  if (std::filesystem::is_directory(status)) return "a directory";
  return "not a regular file (a device, FIFO or socket)";
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  // Absolute first: weakly_canonical leaves a relative path none of whose
  // parts exists as it is, so "x.csv" and "./x.csv" would differ.
  auto resolved = [](const std::filesystem::path& p, std::error_code& ec) {
    const std::filesystem::path absolute = std::filesystem::absolute(p, ec);
    return ec ? absolute : std::filesystem::weakly_canonical(absolute, ec).lexically_normal();
  };
  std::error_code ec1, ec2;
  bool same = resolved(a, ec1) == resolved(b, ec2) && !ec1 && !ec2;
  std::error_code ec;
  if (!same && std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec))
    same = std::filesystem::equivalent(a, b, ec) && !ec;
  return same;
}

void refuse_same_file(const std::filesystem::path& output, const std::string& output_what,
                      const std::filesystem::path& input, const std::string& input_what) {
  if (same_file(output, input))
    throw InputError(output.string() + ": the " + output_what + " would overwrite the " +
                     input_what + " " + input.string() + "; choose another path");
}

void FileRoles::input(const std::filesystem::path& path, const std::string& what) {
  if (!path.empty()) inputs_.push_back({path, what});
}

void FileRoles::inputs(const std::vector<std::string>& paths, const std::string& what) {
  for (const auto& p : paths) input(p, what);
}

void FileRoles::output(const std::filesystem::path& path, const std::string& what) {
  if (!path.empty()) outputs_.push_back({path, what});
}

void FileRoles::check() const {
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Entry& out = outputs_[i];
    for (const Entry& in : inputs_) refuse_same_file(out.path, out.what, in.path, in.what);
    for (std::size_t j = 0; j < i; ++j)
      if (same_file(out.path, outputs_[j].path))
        throw InputError(out.path.string() + ": the " + out.what + " and the " + outputs_[j].what +
                         " would be one file; choose another path");
  }
}

namespace {
thread_local std::vector<InputRecorder*> t_recorders;
}  // namespace

InputRecorder::InputRecorder() { t_recorders.push_back(this); }

InputRecorder::~InputRecorder() {
  for (auto it = t_recorders.begin(); it != t_recorders.end(); ++it)
    if (*it == this) {
      t_recorders.erase(it);
      break;
    }
}

void InputRecorder::record(const std::filesystem::path& path) {
  const std::string text = path.string();
  for (const auto& p : paths_)
    if (p == text) return;
  paths_.push_back(text);
}

std::string read_input_file(const std::filesystem::path& path, std::uintmax_t max_bytes,
                            const std::string& what) {
  for (InputRecorder* r : t_recorders) r->record(path);
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError(path.string() + ": cannot open the " + what + " (No such file or directory)");
  if (std::filesystem::is_directory(status))
    throw InputError(path.string() + ": is a directory, expected a " + what);
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path.string() + ": not a regular file, expected a " + what);
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  auto mib = [](std::uintmax_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
    return std::string(buf);
  };
  if (!ec && size > max_bytes)
    throw InputError(path.string() + ": " + mib(size) + ", larger than the limit of " +
                     mib(max_bytes) + " for a " + what);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw InputError(path.string() + ": cannot open the " + what + " (" + error_text(errno) + ")");
  std::string text;
  char chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw InputError(path.string() + ": cannot read the " + what + " (" + error_text(e) + ")");
    }
    if (n == 0) break;
    text.append(chunk, static_cast<std::size_t>(n));
    if (text.size() > max_bytes) {  // grew while being read
      ::close(fd);
      throw InputError(path.string() + ": larger than the limit of " + mib(max_bytes) + " for a " +
                       what);
    }
  }
  ::close(fd);
  return text;
}

namespace testing {
void fail_writes_after(long long bytes) { g_fault_budget.store(bytes); }
}  // namespace testing

}  // namespace formtune::io
