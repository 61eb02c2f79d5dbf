#pragma once
// Where the pixels of large rasters live. A 6 Mpixel photo as float RGB is 72 MB: in 4 KiB pages that is 18,000
// page faults on first touch, and on a virtual machine each costs microseconds (the Sceaux render spent 40% of
// its source loading in faults and in zeroing memory the decoder then overwrote). Large blocks are therefore
// allocated 2 MiB-aligned and offered to the kernel as transparent huge pages (where the system allows it), and
// elements are default-initialised: a raster that is about to be filled by a decoder or a file read is not
// zeroed first. Code that needs a fill value passes it (Image's constructor does). Freed blocks of up to 32 MiB
// are kept (128 MiB in all) for the next raster of their size. A raster can also be a file's pages (below).
#include <cstddef>
#include <new>
#include <utility>

namespace umbra {

namespace pixel_memory {
constexpr std::size_t kLargeBytes = std::size_t(2) << 20;  // below this ordinary operator new
void* allocate_large(std::size_t bytes);  // throws std::bad_alloc
void free_large(void* p, std::size_t bytes) noexcept;  // kept for reuse when small enough

// A file's bytes as a raster's memory: the calling thread's next large allocation of exactly `bytes` becomes the
// mapping of [offset, offset + bytes) of the open file `fd`, copy-on-write (writes to the raster stay in this
// process; the file is never changed), its pages read ahead and mapped as they are touched. Reading a cache entry into fresh memory makes
// the kernel zero every page first: on a virtual machine that was the largest part of loading the Sceaux
// render's 0.5 GB of item buffers. False (and nothing pending) where the mapping is refused or the size is
// below kLargeBytes: the caller then reads the bytes itself. The file must not be truncated while mapped (cache
// entries are replaced by a rename, never rewritten in place).
bool map_next_allocation(int fd, std::size_t offset, std::size_t bytes);
// Whether the pending mapping was taken (it is dropped either way).
bool take_back_pending_mapping() noexcept;
}  // namespace pixel_memory

template <typename T>
struct PixelAllocator {
  using value_type = T;
  PixelAllocator() noexcept = default;
  template <typename U>
  PixelAllocator(const PixelAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= pixel_memory::kLargeBytes) return static_cast<T*>(pixel_memory::allocate_large(bytes));
    return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T) > 16 ? alignof(T) : 16)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= pixel_memory::kLargeBytes) pixel_memory::free_large(p, bytes);
    else ::operator delete(p, std::align_val_t(alignof(T) > 16 ? alignof(T) : 16));
  }
  // Default-initialisation for resize(n) and vector(n): no zeroing of what is about to be written.
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <typename U>
  bool operator==(const PixelAllocator<U>&) const noexcept { return true; }
  template <typename U>
  bool operator!=(const PixelAllocator<U>&) const noexcept { return false; }
};

}  // namespace umbra
