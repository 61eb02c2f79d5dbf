// Large rasters live in 2 MiB-aligned blocks (transparent huge pages where the system offers them) and are not
// zeroed unless a fill is asked for: what a fill or a copy gives must not change.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>

#include "core/image.hpp"

using namespace umbra;

TEST_CASE("pixel memory: large rasters are 2 MiB-aligned blocks, filled where asked and copied whole", "[core]") {
  const Image<float> filled(1500, 1000, 3, 0.5f);  // 18 MB: a large block
  CHECK(reinterpret_cast<std::uintptr_t>(filled.pixels.data()) % (std::uintptr_t(2) << 20) == 0);
  CHECK(std::all_of(filled.pixels.begin(), filled.pixels.end(), [](float v) { return v == 0.5f; }));
  Image<float> copy = filled;
  copy.at(1499, 999, 2) = 2.f;
  CHECK(filled.at(1499, 999, 2) == 0.5f);
  CHECK(copy.at(0, 0, 0) == 0.5f);
  const Image<std::uint8_t> small(10, 10, 1, 7);  // ordinary memory
  CHECK(small.at(9, 9) == 7);
  auto unfilled = Image<std::uint32_t>::unfilled(2000, 1000, 1);
  CHECK(unfilled.pixels.size() == 2000000);
  unfilled.pixels.back() = 42;
  CHECK(unfilled.pixels.back() == 42);
}

TEST_CASE("pixel memory: a freed large block is reused for the next raster of its size", "[core]") {
  const void* first = nullptr;
  {
    const Image<float> frame(1000, 1000, 3, 1.f);  // 12 MB: kept when freed
    first = frame.pixels.data();
  }
  const Image<float> next(1000, 1000, 3, 2.f);
#if !defined(__SANITIZE_ADDRESS__)
  CHECK(next.pixels.data() == first);
#endif
  CHECK(std::all_of(next.pixels.begin(), next.pixels.end(), [](float v) { return v == 2.f; }));  // filled as asked
}

