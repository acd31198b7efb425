#pragma once
/// @file
/// The Galil emulator (armguard-galil-sim) as a child process, for the tests
/// that kill it mid-run or drive it through the armguard command: started
/// with `args` (which should include "--port", "0"), it prints the port it
/// picked; port() is 0 when it did not start. Stop() ends it as a user
/// would (SIGTERM) and returns what it printed then (its "stopped: ..."
/// statistics); Kill() and the destructor kill it (SIGKILL) and reap it.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace armguard::test {

/// Where the build puts armguard-galil-sim, from any executable of the
/// build's bin tree (tests/<name>, bin/armguard, ...).
inline std::filesystem::path EmulatorExecutableNear(const std::filesystem::path& executable) {
  return executable.parent_path().parent_path() / "drivers" / "galil" / "emulator" /
         "armguard-galil-sim";
}

class ChildEmulator {
 public:
  /// Starts `executable` (default: next to this test executable's build
  /// tree) with `args` and waits for its "listening on" line.
  explicit ChildEmulator(std::vector<std::string> args,
                         std::filesystem::path executable =
                             EmulatorExecutableNear(std::filesystem::canonical("/proc/self/exe"))) {
    if (!std::filesystem::exists(executable)) {
      ADD_FAILURE() << executable << " is missing: build the armguard-galil-sim target";
      return;
    }
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      std::string path = executable.string();
      std::vector<char*> argv{path.data()};
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(path.c_str(), argv.data());
      _exit(127);
    }
    close(out[1]);
    stdout_ = fdopen(out[0], "r");
    char line[256];
    while (stdout_ != nullptr && std::fgets(line, sizeof(line), stdout_) != nullptr) {
      const std::string text(line);
      const auto at = text.find("listening on 127.0.0.1:");
      if (at != std::string::npos) {
        port_ = static_cast<std::uint16_t>(std::stoi(text.substr(at + 23)));
        break;
      }
    }
  }
  ~ChildEmulator() {
    Kill();
    if (stdout_ != nullptr) std::fclose(stdout_);
  }
  ChildEmulator(const ChildEmulator&) = delete;
  ChildEmulator& operator=(const ChildEmulator&) = delete;

  std::uint16_t port() const { return port_; }
  /// SIGTERM, then everything it prints until it exits.
  std::string Stop() {
    std::string text;
    if (pid_ <= 0) return text;
    ::kill(pid_, SIGTERM);
    char line[512];
    while (stdout_ != nullptr && std::fgets(line, sizeof(line), stdout_) != nullptr) text += line;
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    return text;
  }
  void Kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

 private:
  pid_t pid_ = -1;
  FILE* stdout_ = nullptr;
  std::uint16_t port_ = 0;
};

}  // namespace armguard::test
