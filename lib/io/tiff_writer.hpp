#pragma once
// TIFF outputs written with libtiff, so that their tags say what the samples are. OpenImageIO tags any
// 3-channel file RGB and leaves a 2-channel file's second sample undeclared (GDAL's libtiff then warns "Sum of
// Photometric type-related color channels and ExtraSamples doesn't match SamplesPerPixel" on every read), and
// it stamps a DateTime (empty when asked for none). Here data layers are MINISBLACK with every sample past the
// first an unspecified extra sample (GDAL's own choice for multi-band data), pictures are RGB, and DateTime is
// written only under SOURCE_DATE_EPOCH.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/image.hpp"

struct tiff;  // libtiff's TIFF

namespace umbra::io {

enum class TiffSamples { Data, Picture };

struct TiffOptions {
  TiffSamples samples = TiffSamples::Data;
  std::string description;
  std::string date_time;  // TIFF's "YYYY:MM:DD HH:MM:SS"; empty: none
  // Written in place of NaN and infinite samples of a float image (a GeoTIFF's nodata); unset: kept as they are.
  std::optional<double> non_finite_as;
  // Tags past the layout (GeoTIFF keys, GDAL's private tags), set on the open file before its first row. Tags
  // libtiff does not know must have their extender registered before the write (geo/geotiff does).
  std::function<void(::tiff*)> extra_tags;
};

// Writes `image` atomically (core/atomic_file), deflate-compressed, one strip of 16 rows at a time. Integer
// pictures from float values (bits 8 or 16) are converted as OpenImageIO does: v·max rounded half away from
// zero, clamped to 0..max, NaN to 0. Throws umbra::Error naming the file and the system's reason.
template <typename T>
void write_tiff(const std::string& path, const Image<T>& image, const TiffOptions& options);
void write_tiff_quantised(const std::string& path, const Image<float>& image, int bits, const TiffOptions& options);

}  // namespace umbra::io
