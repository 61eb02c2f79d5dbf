// Time strings (umbra-sun --time, a views file's utc_time, a platform's epoch).
#include <string>

#include "core/error.hpp"
#include "sun/sun.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto t = umbra::sun::parse_time(std::string(reinterpret_cast<const char*>(data), size));
    (void)t.text();
  } catch (const umbra::Error&) {
  }
  return 0;
}
