// The JSON files between tools: the first byte picks a views file, a frame file or a light file.
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "geo/frame.hpp"
#include "io/views.hpp"
#include "light/light.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  try {
    switch (data[0] % 3) {
      case 0: umbra::io::read_views(umbra::fuzz::write_file("views.jsonl", data + 1, size - 1)); break;
      case 1: umbra::geo::Frame::read(umbra::fuzz::write_file("frame.json", data + 1, size - 1)); break;
      default: umbra::light::LightModel::read(umbra::fuzz::write_file("light.json", data + 1, size - 1)); break;
    }
  } catch (const umbra::Error&) {
  }
  return 0;
}
