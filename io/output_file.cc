#include "flotilla/output_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <utility>

namespace flotilla {
namespace {

constexpr const char* kTemporarySuffix = ".flotilla-tmp";
constexpr size_t kBufferSize = 1 << 20;

std::string Reason(int error) { return std::strerror(error); }

std::string Directory(const std::string& path) {
  const std::string parent = std::filesystem::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// what a non-regular file is, for messages
const char* KindOf(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// the mode a new file gets: 0666 less the umask, read once (umask can only be read by setting it)
mode_t NewFileMode() {
  static const mode_t mode = [] {
    const mode_t mask = umask(022);
    umask(mask);
    return static_cast<mode_t>(0666 & ~mask);
  }();
  return mode;
}

// after a rename or a creation: the directory's entry on disk too (a power cut keeps the name)
void SyncDirectory(const std::string& path) {
  const int fd = open(Directory(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  fsync(fd);  // best effort: some file systems refuse a directory's fsync
  close(fd);
}

}  // namespace

void CheckReplaceable(const std::string& path) {
  struct stat st;
  if (lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw OutputError("cannot write '" + path + "': " + Reason(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw OutputError("refusing to write '" + path + "': it is " + KindOf(st.st_mode) +
                      ", and outputs only ever replace regular files");
  }
  if (st.st_uid != geteuid()) {
    throw OutputError("refusing to replace '" + path + "': it belongs to another user (uid " +
                      std::to_string(st.st_uid) + ")");
  }
}

bool IsTemporaryName(const std::string& name) {
  const size_t n = std::strlen(kTemporarySuffix);
  return name.size() > n + 1 && name[0] == '.' && name.compare(name.size() - n, n, kTemporarySuffix) == 0;
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  CheckReplaceable(path_);
  const std::string name = std::filesystem::path(path_).filename().string();
  if (name.empty() || name == "." || name == "..") throw OutputError("cannot write '" + path_ + "': not a file name");
  std::string pattern = Directory(path_) + "/." + name + ".XXXXXX" + kTemporarySuffix;
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  fd_ = mkostemps(buffer.data(), static_cast<int>(std::strlen(kTemporarySuffix)), O_CLOEXEC);
  if (fd_ < 0) Fail("cannot create a temporary file beside it", errno);
  temp_ = buffer.data();
  if (fchmod(fd_, NewFileMode()) != 0) {
    const int error = errno;
    Abandon();
    Fail("cannot set the mode of '" + temp_ + "'", error);
  }
  buffer_.reserve(kBufferSize);
}

OutputFile::OutputFile(std::string path, std::string in_progress_path, long long resume_at)
    : path_(std::move(path)), temp_(std::move(in_progress_path)), in_progress_(true) {
  CheckReplaceable(path_);
  if (resume_at < 0) {
    fd_ = open(temp_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, NewFileMode());
    if (fd_ < 0) {
      const int error = errno;
      temp_.clear();  // not ours: never removed
      Fail("cannot create its in-progress file", error);
    }
    SyncDirectory(temp_);
  } else {
    fd_ = open(temp_.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    struct stat st;
    const int error = fd_ < 0 ? errno : fstat(fd_, &st) != 0 ? errno : 0;
    std::string problem = fd_ < 0 ? "cannot open it: " + Reason(error) : error ? "cannot stat it: " + Reason(error) : "";
    if (problem.empty() && !S_ISREG(st.st_mode)) problem = std::string("it is ") + KindOf(st.st_mode);
    if (problem.empty() && st.st_uid != geteuid()) problem = "it belongs to another user";
    if (problem.empty() && st.st_size < resume_at) {
      problem = "it holds " + std::to_string(st.st_size) + " bytes, fewer than the " + std::to_string(resume_at) + " to resume from";
    }
    if (!problem.empty()) {
      if (fd_ >= 0) close(fd_);
      fd_ = -1;
      const std::string file = temp_;
      temp_.clear();  // left as it is
      throw OutputError("cannot resume writing '" + path_ + "' from '" + file + "': " + problem);
    }
  }
  buffer_.reserve(kBufferSize);
}

void OutputFile::Cut(long long size) {
  Flush();
  if (ftruncate(fd_, size) != 0 || lseek(fd_, size, SEEK_SET) != size) Fail("cannot cut it to " + std::to_string(size) + " bytes", errno);
}

void OutputFile::Sync() {
  Flush();
  if (fdatasync(fd_) != 0 && errno != EINVAL && errno != EROFS) Fail("fdatasync", errno);
}

std::string OutputFile::Read(long long offset, size_t count) const {
  std::string bytes(count, '\0');
  size_t done = 0;
  while (done < count) {
    const ssize_t n = pread(fd_, bytes.data() + done, count - done, static_cast<off_t>(offset) + static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw OutputError("cannot read back '" + temp_ + "': " + (n < 0 ? Reason(errno) : std::string("it is shorter")));
    done += static_cast<size_t>(n);
  }
  return bytes;
}

void OutputFile::Keep() noexcept {
  if (fd_ >= 0) {
    try {
      Flush();
    } catch (...) {
    }
    close(fd_);
    fd_ = -1;
  }
  temp_.clear();
  buffer_.clear();
}

OutputFile::~OutputFile() {
  if (!committed_) Abandon();
}

void OutputFile::Fail(const std::string& what, int error) const {
  throw OutputError("writing '" + path_ + "' failed: " + what + ": " + Reason(error));
}

void OutputFile::Write(std::string_view bytes) {
  if (fd_ < 0) throw OutputError("writing '" + path_ + "' failed: the file is already closed");
  if (buffer_.size() + bytes.size() > kBufferSize) Flush();
  if (bytes.size() > kBufferSize) {
    buffer_.assign(bytes);
    Flush();
    return;
  }
  buffer_.append(bytes);
}

void OutputFile::Flush() {
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      buffer_.clear();
      Fail("write", error);
    }
    done += static_cast<size_t>(n);
  }
  buffer_.clear();
}

void OutputFile::Close() {
  if (closed_) return;
  if (fd_ < 0) throw OutputError("writing '" + path_ + "' failed: the file was abandoned");
  Flush();
  if (fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) Fail("fsync", errno);
  const int fd = fd_;
  fd_ = -1;
  if (close(fd) != 0) {
    const int error = errno;
    Abandon();
    Fail("close", error);
  }
  closed_ = true;
}

void OutputFile::Commit() {
  if (committed_) return;
  Close();
  try {
    CheckReplaceable(path_);  // it may have changed while we wrote
  } catch (...) {
    Abandon();
    throw;
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    const std::string temp = temp_;
    Abandon();
    Fail("rename from '" + temp + "'", error);
  }
  committed_ = true;
  SyncDirectory(path_);
}

void OutputFile::Abandon() noexcept {
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
  if (!temp_.empty() && !committed_ && !in_progress_) unlink(temp_.c_str());
  temp_.clear();
  closed_ = false;
  buffer_.clear();
}

void WriteFileAtomically(const std::string& path, std::string_view bytes) {
  OutputFile file(path);
  file.Write(bytes);
  file.Commit();
}

DirectoryReadLock::DirectoryReadLock(const std::string& path) {
  const std::string lock = path + "/.flotilla.lock";
  fd_ = open(lock.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) {
    if (errno == ENOENT) return;  // never a run's: nothing to wait for
    throw OutputError("cannot read '" + path + "': cannot open its lock file '" + lock + "': " + Reason(errno));
  }
  struct stat st;
  if (fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd_);
    fd_ = -1;
    throw OutputError("cannot read '" + path + "': its lock file '" + lock + "' is not a regular file");
  }
  if (flock(fd_, LOCK_SH | LOCK_NB) != 0) {
    const int error = errno;
    close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) throw OutputError("'" + path + "' is in use by a flotilla run writing there (it holds '" + lock + "')");
    throw OutputError("cannot lock '" + path + "' for reading: " + Reason(error));
  }
}

DirectoryReadLock::~DirectoryReadLock() {
  if (fd_ >= 0) close(fd_);  // releases the lock
}

OutputDirectory::OutputDirectory(const std::string& path) : path_(path) {
  struct stat st;
  if (stat(path.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      throw OutputError("output directory '" + path + "' is " + KindOf(st.st_mode) + ", not a directory");
    }
  } else if (errno == ENOENT) {
    if (lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
      throw OutputError("output directory '" + path + "' is a symbolic link to nothing (dangling)");
    }
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw OutputError("cannot create output directory '" + path + "': " + ec.message());
  } else {
    throw OutputError("cannot use output directory '" + path + "': " + Reason(errno));
  }

  // one run at a time: an advisory lock that the kernel releases even when we are killed
  const std::string lock = File(".flotilla.lock");
  lock_fd_ = open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0644);
  if (lock_fd_ < 0) {
    throw OutputError("cannot use output directory '" + path + "': cannot open its lock file '" + lock + "': " +
                      Reason(errno));
  }
  if (fstat(lock_fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(lock_fd_);
    lock_fd_ = -1;
    throw OutputError("cannot use output directory '" + path + "': its lock file '" + lock + "' is not a regular file");
  }
  if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    close(lock_fd_);
    lock_fd_ = -1;
    if (error == EWOULDBLOCK) {
      throw OutputError("output directory '" + path + "' is in use by another flotilla run (or a plot reading it; it holds '" +
                        lock + "')");
    }
    throw OutputError("cannot lock output directory '" + path + "': " + Reason(error));
  }

}

OutputDirectory::~OutputDirectory() {
  if (lock_fd_ >= 0) close(lock_fd_);
}

std::string OutputDirectory::File(const std::string& name) const { return (std::filesystem::path(path_) / name).string(); }

void OutputDirectory::Claim(const std::vector<std::string>& names, const std::vector<std::string>& known,
                            const std::vector<std::string>& keep) {
  // what the previous run claimed, one name a line
  std::string text;
  char buffer[4096];
  for (off_t at = 0;;) {
    const ssize_t n = pread(lock_fd_, buffer, sizeof(buffer), at);
    if (n < 0) throw OutputError("cannot read the lock file in '" + path_ + "': " + Reason(errno));
    if (n == 0 || text.size() > 65536) break;
    text.append(buffer, static_cast<size_t>(n));
    at += n;
  }
  std::vector<std::string> previous;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (std::find(known.begin(), known.end(), line) != known.end()) previous.push_back(line);
  }

  // refuse before touching anything
  for (const std::vector<std::string>* list : {&std::as_const(previous), &names}) {
    for (const std::string& name : *list) CheckReplaceable(File(name));
  }
  // the previous run's files, in its order (the caller puts the summary first), and what this run
  // will replace anyway, so that a failed run leaves none of them; then temporaries
  for (const std::string& name : names) {
    if (std::find(previous.begin(), previous.end(), name) == previous.end()) previous.push_back(name);
  }
  previous.erase(std::remove_if(previous.begin(), previous.end(),
                                [&](const std::string& name) { return std::find(keep.begin(), keep.end(), name) != keep.end(); }),
                 previous.end());
  for (const std::string& name : previous) {
    const std::string file = File(name);
    if (unlink(file.c_str()) != 0 && errno != ENOENT) {
      throw OutputError("cannot remove the earlier run's '" + file + "': " + Reason(errno));
    }
  }
  if (DIR* dir = opendir(path_.c_str())) {
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (!IsTemporaryName(name)) continue;
      for (const std::string& claimed : previous) {
        if (name.rfind("." + claimed + ".", 0) != 0) continue;
        struct stat st;
        const std::string file = File(name);
        if (lstat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == geteuid()) unlink(file.c_str());
      }
    }
    closedir(dir);
  }

  // this run's claim
  std::string claim;
  for (const std::string& name : names) claim += name + "\n";
  if (ftruncate(lock_fd_, 0) != 0 || pwrite(lock_fd_, claim.data(), claim.size(), 0) != static_cast<ssize_t>(claim.size()) ||
      fsync(lock_fd_) != 0) {
    throw OutputError("cannot write the lock file in '" + path_ + "': " + Reason(errno));
  }
}

AppendFile::AppendFile(const std::string& path) : path_(path) {
  CheckReplaceable(path);
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError("cannot open '" + path + "': " + Reason(errno));
  struct stat st;
  if (fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd_);
    fd_ = -1;
    throw OutputError("refusing to write '" + path + "': not a regular file");
  }
  std::string all(static_cast<size_t>(st.st_size), '\0');
  size_t done = 0;
  while (done < all.size()) {
    const ssize_t n = pread(fd_, all.data() + done, all.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      close(fd_);
      fd_ = -1;
      throw OutputError("reading '" + path + "' failed: " + Reason(error));
    }
    done += static_cast<size_t>(n);
  }
  const size_t end = all.rfind('\n');
  kept_ = end == std::string::npos ? std::string() : all.substr(0, end + 1);
  if (kept_.size() != all.size() && ftruncate(fd_, static_cast<off_t>(kept_.size())) != 0) {
    const int error = errno;
    close(fd_);
    fd_ = -1;
    throw OutputError("cutting the partial last line of '" + path + "' failed: " + Reason(error));
  }
  if (lseek(fd_, 0, SEEK_END) < 0) {
    const int error = errno;
    close(fd_);
    fd_ = -1;
    throw OutputError("seeking in '" + path + "' failed: " + Reason(error));
  }
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) close(fd_);
}

void AppendFile::Append(std::string_view lines) {
  if (fd_ < 0) throw OutputError("writing '" + path_ + "' failed: the file is already closed");
  size_t done = 0;
  while (done < lines.size()) {
    const ssize_t n = ::write(fd_, lines.data() + done, lines.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw OutputError("writing '" + path_ + "' failed: " + Reason(errno));
    }
    done += static_cast<size_t>(n);
  }
}

void AppendFile::Close() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  if (fsync(fd) != 0) {
    const int error = errno;
    close(fd);
    throw OutputError("syncing '" + path_ + "' failed: " + Reason(error));
  }
  if (close(fd) != 0) throw OutputError("closing '" + path_ + "' failed: " + Reason(errno));
}

}  // namespace flotilla
