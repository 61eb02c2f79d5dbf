#include "io/tiff_writer.hpp"

#include <tiffio.h>

#include <cerrno>
#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace umbra::io {

namespace {

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

template <typename T>
constexpr std::uint16_t sample_format() {
  if constexpr (std::is_floating_point_v<T>) return SAMPLEFORMAT_IEEEFP;
  else if constexpr (std::is_signed_v<T>) return SAMPLEFORMAT_INT;
  else return SAMPLEFORMAT_UINT;
}

void set_layout(TIFF* tif, int width, int height, int channels, int bits, std::uint16_t format, TiffSamples samples) {
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, std::uint32_t(width));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, std::uint32_t(height));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, std::uint16_t(channels));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, std::uint16_t(bits));
  TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, format);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);
  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, std::uint32_t(16));
  const bool rgb = samples == TiffSamples::Picture && channels >= 3;
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, rgb ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
  const int colour_samples = rgb ? 3 : 1;
  if (channels > colour_samples) {
    // A picture's fourth sample is its (unassociated) alpha; a data layer's extra samples are plain data.
    std::vector<std::uint16_t> extra(std::size_t(channels - colour_samples), EXTRASAMPLE_UNSPECIFIED);
    if (rgb) extra[0] = EXTRASAMPLE_UNASSALPHA;
    TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, std::uint16_t(extra.size()), extra.data());
  }
}

// Opens the temporary, sets the tags, writes `rows(y, buffer)` for every row, flushes; then commits.
template <typename Stored, typename Row>
void write_rows(const std::string& path, int width, int height, int channels, const TiffOptions& options, Row row) {
  if (width <= 0 || height <= 0) fail(path, "", "refusing to write an empty image");
  if (channels < 1 || channels > 64) fail(path, "", "a TIFF output takes 1 to 64 samples per pixel");
  TIFFSetWarningHandler(nullptr);
  TIFFSetErrorHandler(nullptr);  // the failure is reported below with the file named
  AtomicFile file(path);
  {
    errno = 0;
    TiffHandle tif(TIFFOpen(file.temp_path().c_str(), "w"));
    if (!tif) fail(path, "", "cannot create the TIFF" + system_reason());
    set_layout(tif.get(), width, height, channels, int(8 * sizeof(Stored)), sample_format<Stored>(), options.samples);
    if (!options.description.empty()) TIFFSetField(tif.get(), TIFFTAG_IMAGEDESCRIPTION, options.description.c_str());
    if (!options.date_time.empty()) TIFFSetField(tif.get(), TIFFTAG_DATETIME, options.date_time.c_str());
    if (options.extra_tags) options.extra_tags(tif.get());
    std::vector<Stored> buffer(std::size_t(width) * std::size_t(channels));
    for (int y = 0; y < height; ++y) {
      row(y, buffer.data());
      if (TIFFWriteScanline(tif.get(), buffer.data(), std::uint32_t(y), 0) < 0)
        fail(path, "row " + std::to_string(y), "write failed" + system_reason());
    }
    // The last strip and the directory are written here, not by the scanlines: a full disk shows only now.
    if (!TIFFFlush(tif.get())) fail(path, "", "write failed" + system_reason());
  }
  file.commit();
}

// OpenImageIO's float to integer conversion (scaled_conversion): round half away from zero, clamp, NaN to 0.
template <typename Int>
Int quantised(float v) {
  constexpr float top = float(std::numeric_limits<Int>::max());
  float s = v * top;
  s += s < 0 ? -0.5f : 0.5f;
  return Int(s >= 0 ? (s <= top ? s : top) : 0);
}

}  // namespace

template <typename T>
void write_tiff(const std::string& path, const Image<T>& image, const TiffOptions& options) {
  const std::size_t row_values = std::size_t(image.width) * std::size_t(image.channels);
  write_rows<T>(path, image.width, image.height, image.channels, options, [&](int y, T* out) {
    const T* in = image.pixels.data() + std::size_t(y) * row_values;
    std::copy(in, in + row_values, out);
    if constexpr (std::is_floating_point_v<T>) {
      if (options.non_finite_as)
        for (std::size_t i = 0; i < row_values; ++i)
          if (!std::isfinite(out[i])) out[i] = T(*options.non_finite_as);
    }
  });
}

template void write_tiff(const std::string&, const Image<std::uint8_t>&, const TiffOptions&);
template void write_tiff(const std::string&, const Image<std::uint32_t>&, const TiffOptions&);
template void write_tiff(const std::string&, const Image<float>&, const TiffOptions&);
template void write_tiff(const std::string&, const Image<double>&, const TiffOptions&);

void write_tiff_quantised(const std::string& path, const Image<float>& image, int bits, const TiffOptions& options) {
  const std::size_t row_values = std::size_t(image.width) * std::size_t(image.channels);
  auto convert = [&](auto tag) {
    using Int = decltype(tag);
    write_rows<Int>(path, image.width, image.height, image.channels, options, [&](int y, Int* out) {
      const float* in = image.pixels.data() + std::size_t(y) * row_values;
      for (std::size_t i = 0; i < row_values; ++i) out[i] = quantised<Int>(in[i]);
    });
  };
  if (bits == 8) convert(std::uint8_t{});
  else if (bits == 16) convert(std::uint16_t{});
  else fail(path, "", "integer TIFF pictures are 8 or 16 bits, got " + std::to_string(bits));
}

}  // namespace umbra::io
