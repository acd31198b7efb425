#pragma once
/// @file
/// The folder a command writes its run into (`--out DIR`), so that DIR holds
/// one run's files or none:
///
/// - one run per folder: an exclusive lock on DIR.lock beside DIR (flock, so
///   the system releases it however the process ends); a second run into
///   DIR is refused, naming the process that holds it;
/// - the run writes into a fresh DIR.incomplete-<pid> beside DIR, and
///   Commit() puts it in DIR's place (a previous run's DIR is removed). A
///   run that never commits (killed, interrupted by a signal the command
///   does not handle) leaves its files, logs flushed as they were written,
///   in DIR.incomplete-<pid>, and DIR as it was;
/// - DIR must be new, empty, or a folder a run wrote (it holds the marker
///   file kRunMarker): a folder of other files is never replaced.

#include <stdexcept>
#include <string>

namespace armguard::cli {

/// `--out` cannot be used: in use by another run, not creatable or
/// writable, or a folder of other files. Bad input (exit 2).
class OutputFolderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The file every run folder holds, so that a later run knows it may
/// replace the folder.
inline constexpr const char* kRunMarker = ".armguard-run";

/// One run's folder; see the file comment.
class RunFolder {
 public:
  /// Locks `out` and creates the folder to write into. Throws
  /// OutputFolderError naming `command`'s --out, the folder and the reason.
  RunFolder(const std::string& command, const std::string& out);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  /// Where the run writes its files until Commit().
  const std::string& writing() const { return writing_; }
  /// Where its files are after Commit() (`out` as given, without trailing
  /// separators): what messages and replay commands name.
  const std::string& final() const { return final_; }
  /// Puts the run's folder in place of final() (replacing a previous
  /// run's). Throws OutputFolderError when the rename fails.
  void Commit();

 private:
  // The lock file, held (flock) while fd >= 0; released and removed with
  // the folder, also when the constructor throws.
  struct HeldLock {
    std::string path;
    int fd = -1;
    HeldLock() = default;
    HeldLock(const HeldLock&) = delete;
    HeldLock& operator=(const HeldLock&) = delete;
    ~HeldLock();
  };

  std::string command_;
  std::string final_;
  HeldLock lock_;
  std::string writing_;
  bool committed_ = false;
};

}  // namespace armguard::cli
