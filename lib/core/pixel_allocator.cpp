#include "core/pixel_allocator.hpp"

#include <sys/mman.h>

#include <cstdlib>
#include <mutex>
#include <vector>

namespace umbra::pixel_memory {

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
std::size_t rounded(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

// Freed blocks kept for the next raster of the same size: a registration renders the same buffers and
// intermediate images a dozen times, a sequence the same frame's layers every frame, and memory handed back
// to the system comes back zeroed by the kernel and faulted in again (a tenth of umbra-register's time).
// Bounded, so that a run whose sizes change holds little it cannot use. AddressSanitizer builds keep nothing:
// a block reused at once would hide a use after free.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kMostKept = 0;
#else
constexpr std::size_t kMostKept = std::size_t(128) << 20;
#endif
constexpr std::size_t kLargestKept = std::size_t(32) << 20;

struct Kept {
  std::mutex mutex;
  std::vector<std::pair<std::size_t, void*>> blocks;  // rounded size and block, the most recently freed last
  std::size_t bytes = 0;
};
Kept& kept() {
  static Kept* k = new Kept;  // never destroyed: rasters may be freed after static destruction began
  return *k;
}

}  // namespace

// From malloc, 2 MiB-aligned (only aligned blocks take huge pages).
void* allocate_large(std::size_t bytes) {
  const std::size_t size = rounded(bytes);
  if (size <= kLargestKept && kMostKept > 0) {
    Kept& k = kept();
    const std::lock_guard<std::mutex> lock(k.mutex);
    for (auto it = k.blocks.rbegin(); it != k.blocks.rend(); ++it)
      if (it->first == size) {
        void* block = it->second;
        k.blocks.erase(std::next(it).base());
        k.bytes -= size;
        return block;
      }
  }
  void* block = std::aligned_alloc(kHugePage, size);
  if (!block) throw std::bad_alloc();
  madvise(block, size, MADV_HUGEPAGE);  // advice: refused where THP is off, and harmless
  return block;
}

void free_large(void* p, std::size_t bytes) noexcept {
  const std::size_t size = rounded(bytes);
  if (size <= kLargestKept && size <= kMostKept) {
    Kept& k = kept();
    const std::lock_guard<std::mutex> lock(k.mutex);
    while (k.bytes + size > kMostKept && !k.blocks.empty()) {  // the oldest go back to malloc
      std::free(k.blocks.front().second);
      k.bytes -= k.blocks.front().first;
      k.blocks.erase(k.blocks.begin());
    }
    k.blocks.emplace_back(size, p);
    k.bytes += size;
    return;
  }
  std::free(p);
}

}  // namespace umbra::pixel_memory
