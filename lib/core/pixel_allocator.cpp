#include "core/pixel_allocator.hpp"

#include <sys/mman.h>

#include <cstdint>

namespace umbra::pixel_memory {

namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
std::size_t rounded(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }
}  // namespace

void* map_large(std::size_t bytes) {
  const std::size_t size = rounded(bytes);
  // Mapped one huge page larger, then trimmed to a 2 MiB-aligned block: only aligned blocks take huge pages.
  void* raw = mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + kHugePage - 1) / kHugePage * kHugePage;
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t end = start + size + kHugePage, used_end = aligned + size;
  if (end > used_end) munmap(reinterpret_cast<void*>(used_end), end - used_end);
  madvise(reinterpret_cast<void*>(aligned), size, MADV_HUGEPAGE);  // advice: refused where THP is off, and harmless
  return reinterpret_cast<void*>(aligned);
}

void unmap_large(void* p, std::size_t bytes) noexcept { munmap(p, rounded(bytes)); }

}  // namespace umbra::pixel_memory
