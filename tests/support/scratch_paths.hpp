// Scratch files and directories of a test program under GoogleTest's TempDir(), removed when
// the program exits (a test that fails half-way still cleans up), so that runs do not leave
// litter in /tmp.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

namespace ogpoe::test {

/// A fresh path (nothing there) for `name`, unique to this process, removed recursively at exit.
inline std::string scratch_path(const std::string& name) {
  struct Registry {
    std::mutex mutex;
    std::vector<std::string> paths;
    ~Registry() {
      std::error_code ignored;
      for (const std::string& p : paths) std::filesystem::remove_all(p, ignored);
    }
  };
  static Registry registry;
  const std::string p = ::testing::TempDir() + name + "_" + std::to_string(getpid());
  std::error_code ignored;
  std::filesystem::remove_all(p, ignored);
  const std::lock_guard<std::mutex> lock(registry.mutex);
  registry.paths.push_back(p);
  return p;
}

}  // namespace ogpoe::test
