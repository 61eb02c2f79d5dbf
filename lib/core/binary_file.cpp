#include "core/binary_file.hpp"

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace umbra {

void write_exactly(std::FILE* f, const void* data, std::size_t bytes, const std::string& path) {
  if (std::fwrite(data, 1, bytes, f) != bytes) throw Error(path + ": cannot write: " + std::strerror(errno));
}

Checksum64::Checksum64() : state_(XXH3_createState()) {
  if (!state_ || XXH3_64bits_reset(state_) == XXH_ERROR) throw Error("cannot start an XXH3 checksum");
}

Checksum64::~Checksum64() { XXH3_freeState(state_); }

}  // namespace umbra
