#pragma once
// What umbra's content-keyed caches (item buffers, sky fields) share: an entry is opened and its header read
// (magic word and format version first), then used only when the caller's checks hold; otherwise the value is
// made again and stored over the entry. A cache never fails a run: an entry it cannot use or a folder it cannot
// write is a note the caller reports.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include "core/atomic_file.hpp"
#include "core/binary_file.hpp"
#include "core/error.hpp"
#include "core/input_files.hpp"

namespace umbra {

struct CacheOutcome {
  std::string path;         // the entry
  bool from_cache = false;  // read (and checked), or made
  bool stored = false;      // made and written to the cache
  std::string note;         // why an entry there was not used, or could not be written ("" when all went well)
};

// The entry at `path` with its header read, when it holds `magic` and `version` (Header's first members: char
// magic[8], std::uint32_t version); otherwise null, and `why` says why.
template <class Header>
BinaryFile open_entry(const std::string& path, const char (&magic)[8], std::uint32_t version, Header& header,
                      const std::string& kind, std::string& why) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    why = "not a regular file";
    return nullptr;
  }
  BinaryFile f(std::fopen(path.c_str(), "rb"));
  if (!f) {
    why = std::strerror(errno);
    return nullptr;
  }
  if (!read_exactly(f.get(), &header, sizeof header) || std::memcmp(header.magic, magic, sizeof magic) != 0 ||
      header.version != version) {
    why = "not " + kind + " entry of this version";
    return nullptr;
  }
  return f;
}

// Writes an entry whole or not at all: `write(file)` into a temporary beside `path` (its folders made), renamed
// onto it once closed. Throws umbra::Error naming the file and the system's reason.
template <class Write>
void write_entry_atomically(const std::string& path, Write write) {
  create_folders(std::filesystem::path(path).parent_path());
  AtomicFile file(path);
  {
    BinaryFile f(std::fopen(file.temp_path().c_str(), "wb"));
    if (!f) throw Error(file.temp_path().string() + ": cannot create: " + std::strerror(errno));
    write(f.get());
    if (std::fclose(f.release()) != 0) throw Error(path + ": cannot write: " + std::strerror(errno));
  }
  file.commit();
}

// `read(why)`: the entry's value once every check holds, or none with `why`; else `make()`, then `write(value)`
// (an Error there becomes a note). The outcome's path must be set.
template <class T, class Read, class Make, class Write>
T fetch_or_make(CacheOutcome& out, const std::string& remade, Read read, Make make, Write write) {
  std::error_code ec;
  if (std::filesystem::exists(out.path, ec)) {
    std::string why;
    if (std::optional<T> value = read(why)) {
      out.from_cache = true;
      declare_input(out.path, "a cache entry it uses");
      return std::move(*value);
    }
    out.note = out.path + ": cache entry not used (" + why + "); " + remade;
  }
  T value = make();
  try {
    write(value);
    out.stored = true;
  } catch (const Error& e) {
    out.note += (out.note.empty() ? "" : "; ") + std::string("not stored in the cache: ") + e.what();
  }
  return value;
}

}  // namespace umbra
