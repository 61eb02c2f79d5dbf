#pragma once
// What every fuzz harness shares: the bytes as a file the reader under test opens (readers take paths, as the
// tools do), and the rule that the only way out of a reader is umbra::Error, a located message. Anything else
// (another exception, a crash, a sanitizer report, a hang) is a finding. The same harnesses run under libFuzzer
// (make fuzz) and, through replay_main.cpp, over the corpus and the regressions in every `make test`.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace umbra::fuzz {

// A folder of this process's own, made once, for the files a harness writes.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("umbra-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const auto path = scratch() / name;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path.string();
}

inline std::string write_file(const std::string& name, const std::string& text) {
  return write_file(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace umbra::fuzz
