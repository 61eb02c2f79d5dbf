// Large rasters live in 2 MiB-aligned blocks (transparent huge pages where the system offers them) and are not
// zeroed unless a fill is asked for: what a fill or a copy gives must not change. A raster can be a file's pages.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "core/image.hpp"
#include "core/pixel_allocator.hpp"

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


TEST_CASE("pixel memory: a raster can be a file's pages, copy-on-write: the file never changes", "[core]") {
  const auto path = std::filesystem::temp_directory_path() / ("umbra-mapped-" + std::to_string(::getpid()) + ".bin");
  const std::size_t offset = 100;  // not on a page boundary, as a cache entry's pixels after its header
  const int w = 1024, h = 1024;    // 4 MiB of uint32
  std::vector<std::uint32_t> values(std::size_t(w) * h);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = std::uint32_t(i * 2654435761u);
  {
    std::ofstream out(path, std::ios::binary);
    out << std::string(offset, 'h');
    out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * 4));
  }
  const int fd = ::open(path.c_str(), O_RDONLY);
  REQUIRE(fd >= 0);
  // Read-only files map too: the mapping is private, never written back.
  REQUIRE(pixel_memory::map_next_allocation(fd, offset, values.size() * 4));
  {
    auto image = Image<std::uint32_t>::unfilled(w, h, 1);
    REQUIRE(pixel_memory::take_back_pending_mapping());  // the raster took the mapping
    ::close(fd);  // the mapping outlives the descriptor
    CHECK(std::equal(values.begin(), values.end(), image.pixels.begin()));
    image.at(5, 7) = 1;  // a private copy of that page
    CHECK(image.at(5, 7) == 1);
    Image<std::uint32_t> copy = image;  // ordinary memory
    CHECK(copy.at(5, 7) == 1);
  }  // unmapped here
  std::ifstream in(path, std::ios::binary);
  in.seekg(std::streamoff(offset + (7 * std::size_t(w) + 5) * 4));
  std::uint32_t stored = 0;
  in.read(reinterpret_cast<char*>(&stored), 4);
  CHECK(stored == values[7 * std::size_t(w) + 5]);
  // A size no large raster has, or a small one: nothing is pending, the caller reads.
  const int again = ::open(path.c_str(), O_RDONLY);
  REQUIRE(pixel_memory::map_next_allocation(again, offset, values.size() * 4));
  { const auto other = Image<std::uint32_t>::unfilled(w, h / 2, 1); }  // another size: not the mapping
  CHECK_FALSE(pixel_memory::take_back_pending_mapping());
  CHECK_FALSE(pixel_memory::map_next_allocation(again, offset, 1000));
  ::close(again);
  std::filesystem::remove(path);
}
