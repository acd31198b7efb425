#include "armguard/cli/run_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace armguard::cli {

namespace fs = std::filesystem;

namespace {

std::string Pid() { return std::to_string(static_cast<long>(::getpid())); }

// "out/" and "out" name the same folder; "/" stays "/".
std::string WithoutTrailingSeparators(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

}  // namespace

RunFolder::RunFolder(const std::string& command, const std::string& out)
    : command_(command), final_(WithoutTrailingSeparators(out)) {
  const std::string flag = "armguard " + command + ": --out '" + final_ + "' ";
  const fs::path absolute = fs::absolute(final_).lexically_normal();
  const fs::path parent = absolute.parent_path();
  if (absolute.filename().empty() || absolute == parent) {
    throw OutputFolderError(flag + "is not accepted; accepted: a folder other than / (the run " +
                            "writes its files beside it, then moves them into it)");
  }
  std::error_code error;
  fs::create_directories(parent, error);
  if (error) {
    throw OutputFolderError(flag + "cannot be created: " + parent.string() + ": " +
                            error.message() +
                            "; accepted: a folder this user can create and write");
  }

  // The lock. The file is removed when the run ends, so a lock taken on a
  // file another run has just removed is no lock: take it again on the
  // file the path names now.
  lock_.path = absolute.string() + ".lock";
  for (int attempt = 0; lock_.fd < 0; ++attempt) {
    const int fd = ::open(lock_.path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw OutputFolderError(flag + "cannot be written: " + lock_.path + ": " +
                              std::strerror(errno) +
                              "; accepted: a folder this user can create and write");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char holder[32] = {};
      const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
      ::close(fd);
      const std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "?";
      throw OutputFolderError(flag + "is in use by another run, process " + pid + " (it holds " +
                              lock_.path + "); accepted: a folder no other run writes into (wait " +
                              "for that run to end, or give another --out)");
    }
    struct stat held {};
    struct stat named {};
    if (::fstat(fd, &held) == 0 && ::stat(lock_.path.c_str(), &named) == 0 &&
        held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
      lock_.fd = fd;
    } else {
      ::close(fd);
      if (attempt > 100) {
        throw OutputFolderError(
            flag + "could not be locked: " + lock_.path +
            " keeps being replaced; accepted: a folder no other run writes into");
      }
    }
  }
  const std::string pid = Pid();
  if (::ftruncate(lock_.fd, 0) != 0 ||
      ::pwrite(lock_.fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the number; only a second run's message lacks it.
  }

  const fs::file_status status = fs::status(absolute, error);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) {
      throw OutputFolderError(flag + "exists and is not a folder; accepted: a folder (created " +
                              "if missing)");
    }
    if (!fs::is_empty(absolute, error) && !fs::exists(absolute / kRunMarker, error)) {
      throw OutputFolderError(flag + "holds files no armguard run wrote (it has no " +
                              std::string(kRunMarker) + "); accepted: a new or empty folder, " +
                              "or one an armguard run wrote (the new run replaces it)");
    }
  }
  // A fresh folder: a process with this number may have left one.
  std::string writing = absolute.string() + ".incomplete-" + pid;
  for (int k = 2; fs::exists(writing, error); ++k) {
    writing = absolute.string() + ".incomplete-" + pid + "-" + std::to_string(k);
  }
  if (!fs::create_directory(writing, error) || error) {
    throw OutputFolderError(flag + "cannot be written: " + writing + ": " + error.message() +
                            "; accepted: a folder this user can create and write");
  }
  writing_ = writing;
  std::ofstream marker(fs::path(writing_) / kRunMarker);
  marker << "armguard " << command << "\n";
  if (!marker) {
    throw OutputFolderError(flag + "cannot be written: " + writing_ +
                            "; accepted: a folder this user can create and write");
  }
}

void RunFolder::Commit() {
  const fs::path target = fs::absolute(final_).lexically_normal();
  std::error_code error;
  if (fs::exists(target, error)) {
    if (fs::is_empty(target, error)) {
      fs::remove(target, error);
    } else {
      // A previous run's folder (the constructor checked its marker): out of
      // the way first, so that a failure leaves it whole under its new name.
      const fs::path previous = target.string() + ".replaced-" + Pid();
      fs::rename(target, previous, error);
      if (error) {
        throw OutputFolderError("armguard " + command_ + ": cannot replace " + final_ + ": " +
                                error.message() + "; this run's files are in " + writing_);
      }
      fs::rename(writing_, target, error);
      if (error) {
        throw OutputFolderError("armguard " + command_ + ": cannot move " + writing_ + " to " +
                                final_ + ": " + error.message() + "; the previous run's files " +
                                "are in " + previous.string());
      }
      fs::remove_all(previous, error);
      committed_ = true;
      return;
    }
  }
  fs::rename(writing_, target, error);
  if (error) {
    throw OutputFolderError("armguard " + command_ + ": cannot move " + writing_ + " to " + final_ +
                            ": " + error.message());
  }
  committed_ = true;
}

RunFolder::~RunFolder() {
  std::error_code error;
  // A run that wrote nothing leaves nothing; one that wrote something keeps
  // it in its incomplete folder.
  if (!committed_ && !writing_.empty()) {
    bool only_marker = true;
    for (const auto& entry : fs::directory_iterator(writing_, error)) {
      if (entry.path().filename() != kRunMarker) only_marker = false;
    }
    if (only_marker && !error) fs::remove_all(writing_, error);
  }
}

RunFolder::HeldLock::~HeldLock() {
  if (fd < 0) return;
  ::unlink(path.c_str());
  ::close(fd);
}

}  // namespace armguard::cli
