#pragma once
// Where the real scenes are; tests that need them print "SKIPPED:" (CTest marks them skipped) when absent.
#include <catch2/catch.hpp>
#include <filesystem>
#include <iostream>
#include <string>

inline std::string data_path(const std::string& relative) { return std::string(UMBRA_DATA_DIR) + "/" + relative; }

#define REQUIRE_DATA(relative)                                                                                 \
  do {                                                                                                         \
    if (!std::filesystem::exists(data_path(relative))) {                                                       \
      std::cout << "SKIPPED: real test data " << data_path(relative)                                           \
                << " is absent (it lives in ../shared/data beside the project; see README)" << std::endl;      \
      return;                                                                                                  \
    }                                                                                                          \
  } while (0)

// A fresh empty folder under the build tree for one test's files.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(UMBRA_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}
