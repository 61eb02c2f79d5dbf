#pragma once
// The raw files of umbra's caches (item buffers, sky fields): a C file that closes itself, whole reads and writes,
// and the XXH3-64 checksum of several arrays that an entry stores after its contents.
#include <xxhash.h>

#include <cstdio>
#include <memory>
#include <string>

namespace umbra {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using BinaryFile = std::unique_ptr<std::FILE, FileCloser>;

// False on a short read (end of file or an error).
inline bool read_exactly(std::FILE* f, void* data, std::size_t bytes) { return std::fread(data, 1, bytes, f) == bytes; }
// Throws umbra::Error naming `path` and the system's reason.
void write_exactly(std::FILE* f, const void* data, std::size_t bytes, const std::string& path);

// XXH3-64 over arrays added in turn.
class Checksum64 {
 public:
  Checksum64();
  ~Checksum64();
  Checksum64(const Checksum64&) = delete;
  Checksum64& operator=(const Checksum64&) = delete;
  template <class T>
  Checksum64& add(const T* data, std::size_t count) {
    XXH3_64bits_update(state_, data, count * sizeof(T));
    return *this;
  }
  std::uint64_t digest() const { return XXH3_64bits_digest(state_); }

 private:
  XXH3_state_t* state_;
};

}  // namespace umbra
