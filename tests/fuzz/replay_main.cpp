// Runs a fuzz harness over files, without libFuzzer: the corpus and the regressions as a test in every build.
// Usage: fuzz_X FILE_OR_FOLDER...  (exit 0 when every input ends normally or in umbra::Error)
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  std::size_t inputs = 0;
  for (int a = 1; a < argc; ++a) {
    std::vector<std::filesystem::path> files;
    if (!std::filesystem::exists(argv[a])) {  // a harness's regressions folder before its first finding
      std::cout << argv[0] << ": " << argv[a] << " does not exist (no inputs there yet)\n";
      continue;
    }
    if (std::filesystem::is_directory(argv[a])) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(argv[a]))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.emplace_back(argv[a]);
    }
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++inputs;
    }
  }
  std::cout << argv[0] << ": " << inputs << " inputs replayed\n";
  return inputs > 0 ? 0 : 1;
}
