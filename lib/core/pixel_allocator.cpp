#include "core/pixel_allocator.hpp"

#include <sys/mman.h>

#include <cstdlib>

namespace umbra::pixel_memory {

namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
std::size_t rounded(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }
}  // namespace

// From malloc, 2 MiB-aligned (only aligned blocks take huge pages): a block freed and asked for again (the next
// frame of a sequence) is then reused without faulting its pages in again, where a fresh mapping per raster
// would zero and fault every frame's memory anew.
void* allocate_large(std::size_t bytes) {
  const std::size_t size = rounded(bytes);
  void* block = std::aligned_alloc(kHugePage, size);
  if (!block) throw std::bad_alloc();
  madvise(block, size, MADV_HUGEPAGE);  // advice: refused where THP is off, and harmless
  return block;
}

void free_large(void* p) noexcept { std::free(p); }

}  // namespace umbra::pixel_memory
