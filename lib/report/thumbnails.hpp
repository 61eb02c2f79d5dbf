#pragma once
// PNG thumbnails of whatever a run wrote: 8-bit images as they are, float images and rasters stretched between
// their 0.5 and 99.5 % points (io::read_image_preview; a GeoTIFF's nodata left black), shrunk by whole-pixel boxes to a longest side.
#include <string>

namespace umbra::report {

// Writes `thumbnail` (PNG) from `source`; throws umbra::Error naming the file it cannot read.
void write_thumbnail(const std::string& source, const std::string& thumbnail, int longest_side);

}  // namespace umbra::report
