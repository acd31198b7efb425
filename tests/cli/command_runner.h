#pragma once
/// @file
/// Running the built `armguard` executable from a test: a fixture with a
/// fresh directory per test, the command's exit status, stdout and stderr.
/// The executable's path comes from cli/CMakeLists.txt (ARMGUARD_EXECUTABLE).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace armguard::cli::testing {

namespace fs = std::filesystem;

#ifndef ARMGUARD_EXECUTABLE
#error "cli/CMakeLists.txt passes the path of the armguard executable"
#endif

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline int CountLines(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

inline void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// A fresh directory per test.
class CommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("armguard_") + info->test_suite_name() + "_" +
                                        std::to_string(getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Starts armguard with `args`; stdout and stderr go to files (named
  // after `tag`, so that runs at the same time keep theirs apart).
  pid_t Start(const std::vector<std::string>& args, const std::string& tag = "") {
    return StartProgram(ARMGUARD_EXECUTABLE, args, tag);
  }

  // Starts `program` (a path) with `args`, as Start().
  pid_t StartProgram(const std::string& program, const std::vector<std::string>& args,
                     const std::string& tag = "") {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string out = (dir_ / (tag + "stdout.txt")).string();
    const std::string err = (dir_ / (tag + "stderr.txt")).string();
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> storage = {program};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& arg : storage) argv.push_back(arg.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    EXPECT_EQ(posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    return pid;
  }

  Outcome Wait(pid_t pid, const std::string& tag = "") {
    int status = 0;
    EXPECT_EQ(waitpid(pid, &status, 0), pid);
    Outcome outcome;
    outcome.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    outcome.out = ReadFile(dir_ / (tag + "stdout.txt"));
    outcome.err = ReadFile(dir_ / (tag + "stderr.txt"));
    return outcome;
  }

  Outcome Run(const std::vector<std::string>& args) { return Wait(Start(args)); }
  Outcome RunProgram(const std::string& program, const std::vector<std::string>& args) {
    return Wait(StartProgram(program, args));
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::string Scenario(const std::string& name, const std::string& text) const {
    WriteFile(dir_ / name, text);
    return Path(name);
  }

  fs::path dir_;
};

}  // namespace armguard::cli::testing
