#include "core/pixel_allocator.hpp"

#include <sys/mman.h>
#include <unistd.h>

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

// Rasters that are a file's mapped pages: where each mapping starts and how long it is, by the raster's address.
struct Mapped {
  std::mutex mutex;
  std::vector<std::pair<void*, std::pair<void*, std::size_t>>> blocks;
};
Mapped& mapped() {
  static Mapped* m = new Mapped;  // never destroyed, as kept()
  return *m;
}

struct PendingMapping {
  void* raster = nullptr;  // the mapping's first byte of the raster
  void* start = nullptr;   // the mapping itself (page-aligned)
  std::size_t length = 0, bytes = 0;
};
thread_local PendingMapping pending;

void* take_pending(std::size_t bytes) {
  if (!pending.raster || pending.bytes != bytes) return nullptr;
  void* raster = pending.raster;
  {
    Mapped& m = mapped();
    const std::lock_guard<std::mutex> lock(m.mutex);
    m.blocks.push_back({raster, {pending.start, pending.length}});
  }
  pending = PendingMapping{};
  return raster;
}

// Unmaps p when it is a mapped raster.
bool unmap(void* p) noexcept {
  Mapped& m = mapped();
  const std::lock_guard<std::mutex> lock(m.mutex);
  for (auto it = m.blocks.begin(); it != m.blocks.end(); ++it)
    if (it->first == p) {
      munmap(it->second.first, it->second.second);
      m.blocks.erase(it);
      return true;
    }
  return false;
}

}  // namespace

bool map_next_allocation(int fd, std::size_t offset, std::size_t bytes) {
  take_back_pending_mapping();
  if (bytes < kLargeBytes) return false;
  const std::size_t page = std::size_t(sysconf(_SC_PAGESIZE));
  const std::size_t start = offset / page * page, length = offset - start + bytes;
  // Not MAP_POPULATE: on a private writable mapping it breaks copy-on-write for every page (a copy of the file
  // in fresh memory, the very cost avoided). Read faults map the page cache's own pages, 16 at a time.
  void* map = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE, fd, off_t(start));
  if (map == MAP_FAILED) return false;
  madvise(map, length, MADV_WILLNEED);
  pending = PendingMapping{static_cast<char*>(map) + (offset - start), map, length, bytes};
  return true;
}

bool take_back_pending_mapping() noexcept {
  if (!pending.raster) return true;
  munmap(pending.start, pending.length);
  pending = PendingMapping{};
  return false;
}

// From malloc, 2 MiB-aligned (only aligned blocks take huge pages); or the pending mapping of a file.
void* allocate_large(std::size_t bytes) {
  if (void* raster = take_pending(bytes)) return raster;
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
  if (unmap(p)) return;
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
