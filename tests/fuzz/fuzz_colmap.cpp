// COLMAP models, binary and text: the first byte picks the form and which of the three files the rest is; the
// other two are a small valid model's (one camera, one image, one point).
#include <filesystem>

#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "io/colmap_model.hpp"
#include "io/views.hpp"

namespace {

const char* const kCamerasTxt = "1 OPENCV 64 48 60 60 32 24 0.01 0 0 0\n";
const char* const kImagesTxt = "1 1 0 0 0 0 0 5 1 a.png\n32 24 1\n";
const char* const kPointsTxt = "1 0 0 0 255 255 255 0.5 1 0\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  namespace fs = std::filesystem;
  const fs::path dir = umbra::fuzz::scratch() / "model";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const bool binary = data[0] & 1;
  const int which = (data[0] >> 1) % 3;
  const char* const names[3][2] = {{"cameras.txt", "cameras.bin"}, {"images.txt", "images.bin"}, {"points3D.txt", "points3D.bin"}};
  const char* const texts[3] = {kCamerasTxt, kImagesTxt, kPointsTxt};
  for (int f = 0; f < 3; ++f) {
    const std::string name = std::string("model/") + names[f][binary];
    if (f == which) umbra::fuzz::write_file(name, data + 1, size - 1);
    else if (!binary) umbra::fuzz::write_file(name, texts[f]);
    else umbra::fuzz::write_file(name, std::string(8, '\0'));  // an empty binary file: a count of 0
  }
  try {
    const auto model = umbra::io::read_colmap_model(dir, binary ? umbra::io::ColmapFormat::Binary : umbra::io::ColmapFormat::Text);
    umbra::io::views_from_colmap(model, "images");
  } catch (const umbra::Error&) {
  }
  return 0;
}
