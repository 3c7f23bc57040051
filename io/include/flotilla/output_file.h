// Output files that never destroy what they were not asked to write. A file is written under a
// unique temporary name beside its final one and renamed over it only on Commit(), so a reader
// sees the old file or the whole new one; every write, flush and close is checked. What is at an
// output path is replaced only when it is a regular file owned by this user: a symlink, device,
// FIFO, directory or somebody else's file is refused, never followed.
#ifndef FLOTILLA_OUTPUT_FILE_H_
#define FLOTILLA_OUTPUT_FILE_H_

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace flotilla {

// an output could not be written; the message names the file and the reason (errno)
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws OutputError unless `path` is absent or a regular file owned by this user.
void CheckReplaceable(const std::string& path);

// Temporary files are named ".<final name>.<random>.flotilla-tmp"; this tells one.
bool IsTemporaryName(const std::string& file_name);

class OutputFile {
 public:
  // checks the final path and creates the temporary file (O_EXCL); throws OutputError
  explicit OutputFile(std::string path);
  ~OutputFile();  // without Commit(): removes the temporary file
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // A file that a checkpointed run writes under a fixed name beside its final one, so that a
  // resumed run finds it (a checkpoint says how much of it is good). `resume_at` < 0: created
  // afresh (O_EXCL); otherwise the file there (a regular file of this user's, not a link) is
  // opened, and must hold at least `resume_at` bytes: Cut(resume_at) goes on from there. Throws
  // OutputError.
  OutputFile(std::string path, std::string in_progress_path, long long resume_at);

  void Write(std::string_view bytes);  // buffered; throws OutputError on a failed write
  void Flush();                        // writes the buffer out
  void Sync();                         // Flush, then fdatasync: on disk before a checkpoint says so
  void Cut(long long size);            // Flush, then drop what is beyond `size` and go on from there
  // reads `count` bytes from `offset` of what is written so far (after a Flush)
  std::string Read(long long offset, size_t count) const;
  // flushes, syncs and closes, all checked: after this only the rename is left, so several
  // files can be closed first and committed together
  void Close();
  // Close() unless done, then checks the final path again and renames over it
  void Commit();
  // closes and removes the temporary file (an in-progress file is closed and kept: a checkpoint
  // may count on it); never throws
  void Abandon() noexcept;
  // closes, flushing what it can, and leaves the file where it is (an in-progress file for a
  // resume); never throws
  void Keep() noexcept;

  const std::string& path() const { return path_; }
  // for writers that open the file themselves (e.g. libavformat): write here, then Commit()
  const std::string& temporary_path() const { return temp_; }
  bool committed() const { return committed_; }

 private:
  [[noreturn]] void Fail(const std::string& what, int error) const;

  std::string path_, temp_;
  int fd_ = -1;
  std::string buffer_;
  bool closed_ = false, committed_ = false;
  bool in_progress_ = false;  // a resumable run's file: never removed, only renamed by Commit
};

// A journal: a file that grows by whole lines, each written at once (a process killed between two
// leaves the earlier ones whole). Opening keeps what is there up to its last complete line and
// cuts off a partial one; the path must be absent or a regular file of this user's.
class AppendFile {
 public:
  explicit AppendFile(const std::string& path);  // throws OutputError
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  const std::string& kept() const { return kept_; }  // the complete lines found at opening
  void Append(std::string_view lines);  // whole lines; throws OutputError
  void Close();                         // syncs and closes, checked

 private:
  std::string path_, kept_;
  int fd_ = -1;
};

// Writes a whole file atomically: OutputFile, Write, Commit.
void WriteFileAtomically(const std::string& path, std::string_view bytes);

// An output directory held for one run: created if missing (a symlink to a directory is
// followed, anything else that is not a directory refused) and locked against a second run. The
// lock file also records which files the run claims, so that the next run removes exactly those
// (an earlier run's outputs, and its temporaries if it was killed) and nothing of the user's.
// Throws OutputError.
class OutputDirectory {
 public:
  explicit OutputDirectory(const std::string& path);
  ~OutputDirectory();  // releases the lock
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  // "<dir>/<name>"
  std::string File(const std::string& name) const;
  // Removes what the previous run here claimed (names from `known` only: the lock file is not
  // trusted further), what this run will write (`names`), and the temporaries of the previous
  // run's, then claims `names` for this run. Refuses (before removing anything) what
  // CheckReplaceable refuses.
  // `keep`: of `names`, files a resumed run goes on with (left in place, still claimed).
  void Claim(const std::vector<std::string>& names, const std::vector<std::string>& known,
             const std::vector<std::string>& keep = {});

 private:
  std::string path_;
  int lock_fd_ = -1;
};

// A run's directory held for reading (plot): a shared lock on its .flotilla.lock, so that no run
// starts writing there meanwhile, while other readers may share it. A directory without a lock
// file (no run ever wrote there) is read without one; nothing is created. Throws OutputError
// when a run holds the directory.
class DirectoryReadLock {
 public:
  explicit DirectoryReadLock(const std::string& path);
  ~DirectoryReadLock();
  DirectoryReadLock(const DirectoryReadLock&) = delete;
  DirectoryReadLock& operator=(const DirectoryReadLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace flotilla

#endif  // FLOTILLA_OUTPUT_FILE_H_
