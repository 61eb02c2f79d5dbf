#pragma once
// Item buffers kept on disk under a key made of what determines them, so that every run after the first reads
// them instead of casting them again (a movie, a dataset, a study: the same photos and model again and again).
// The key is a 128-bit hash (XXH3) of the mesh's vertices and faces, bit for bit; of the sensor's size and the
// rays it casts through 17 x 17 pixels, bit for bit (its lens, pose, platform, RPC and frame all show there);
// of the sampling and depth kind; and of this format's version. The cache is checked, not trusted: an entry is
// used only when its header holds the key and the size, its pixels' checksum holds, and 2000 rays cast again
// agree with it. Otherwise the buffer is cast again and stored over the entry, and the reason is reported.
#include <cstdint>
#include <string>

#include "core/cache_entry.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::raycast {

struct ItemBufferKey {
  std::uint64_t high = 0, low = 0;
  std::string hex() const;  // 32 hexadecimal digits: the entry's file name
  bool operator==(const ItemBufferKey& other) const { return high == other.high && low == other.low; }
};

ItemBufferKey item_buffer_key(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options);

// The buffer must be this scene's as this sensor sees it: the sensor's size, and 2000 pixels spread over the
// image cast again agree (face, and depth of `kind` to 1e-4 relative) where the buffer has a face, on at least
// 90% of them (a supersampled buffer keeps the majority face, not the centre ray's). Throws umbra::Error
// naming `where` and what disagrees.
void check_item_buffer(const Scene& scene, const sensor::Sensor& sensor, const ItemBuffer& buffer, DepthKind kind,
                       const std::string& where);

struct CachedItemBuffer : CacheOutcome {  // path: DIR/KEY.ibuf
  ItemBuffer buffer;
};

// The item buffer of `sensor` from the cache folder `dir` (created when missing), or cast and stored there. An
// entry that fails its checks, or a folder that cannot be written, is not an error: the buffer is cast, and
// `note` says what happened (the caller reports it). Entries are written whole or not at all (a temporary,
// then a rename), so concurrent runs sharing a folder see either nothing or a complete entry.
CachedItemBuffer cached_item_buffer(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options,
                                    const std::string& dir);

}  // namespace umbra::raycast
