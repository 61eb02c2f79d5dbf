#pragma once
// Sky fields kept on disk under a key made of what determines them, so that the fit, the albedo and every render
// of a scene cast them once (a field is 0.3-0.5 s of a 320 x 240 relit render, and the same for every sun). The
// key is a 128-bit hash (XXH3) of the mesh's vertices and faces, bit for bit, of the sky options and of this
// format's version. The cache is checked, not trusted: an entry is used only when its header holds the key and
// its sizes the grid's, its contents their checksum, and 16 of its faces cast again agree to the bit. Otherwise
// the field is cast again and stored over the entry, and the reason is reported (raycast/item_buffer_cache.hpp
// does the same for item buffers).
#include <string>

#include "core/cache_entry.hpp"
#include "light/sky_field.hpp"

namespace umbra::light {

struct CachedSkyField : CacheOutcome {  // path: DIR/KEY.usky
  SkyField field;
};

// The sky field from the cache folder `dir` (created when missing), or cast and stored there. An entry that
// fails its checks, or a folder that cannot be written, is not an error: the field is cast, and `note` says
// what happened. Entries are written whole or not at all (a temporary, then a rename).
CachedSkyField cached_sky_field(const raycast::Scene& scene, const SkyOptions& options, const std::string& dir);

}  // namespace umbra::light
