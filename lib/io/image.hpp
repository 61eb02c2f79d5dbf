#pragma once
// Images and buffers through OpenImageIO. Outputs go through a temporary name (core/atomic_file).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/image.hpp"

namespace umbra::io {

// Reads any format OpenImageIO knows, converted to float (8-bit images scaled to 0..1).
Image<float> read_image_float(const std::string& path);
// Reads the samples as the numbers they store, integers not scaled (a DSM in int16 metres, a 12-bit count):
// what rasters of measurements need, where read_image_float would map integers to 0..1.
Image<float> read_image_values(const std::string& path);
// Reads a 32-bit integer image (item buffers); throws naming the file when it stores another type.
Image<std::uint32_t> read_image_u32(const std::string& path);
// Reads and converts to 8-bit, 1 to 4 channels as stored.
Image<std::uint8_t> read_image_u8(const std::string& path);
// Width and height without reading the pixels.
// For looking at: 8-bit images as they are, others (float, 16-bit) stretched over their 0.5-99.5 percentiles;
// pixels equal to `nodata` (a raster's) are left out of the stretch and black, as NaN is (all black: no value).
Image<std::uint8_t> read_image_preview(const std::string& path, std::optional<double> nodata = std::nullopt);
std::pair<int, int> image_size(const std::string& path);
// Bits per sample of the file's integer samples (8, 16, 32: what read_image_float scales to 0..1), 0 for float.
int integer_bits(const std::string& path);
// Whether the file stores 8-bit values (photos: sRGB-encoded, not proportional to light).
bool is_8bit(const std::string& path);
// The sRGB transfer function undone, in place (values in 0..1): what a radiometric model needs from a photo.
void srgb_to_linear(Image<float>& image);
// An image proportional to light: encoding "srgb" decodes, "linear" keeps, "auto" decodes 8-bit files (photos)
// and keeps others (radiances). `decoded` says which happened.
Image<float> read_image_linear(const std::string& path, const std::string& encoding, bool* decoded = nullptr);

// Luminance (Rec. 709) of an image with 1, 3 or 4 channels.
Image<float> to_gray(const Image<float>& image);

void write_image(const std::string& path, const Image<float>& image);
void write_image(const std::string& path, const Image<std::uint32_t>& image);
void write_image(const std::string& path, const Image<double>& image);  // float64 TIFF: coordinates
// With what the values mean in the file's own metadata (TIFF ImageDescription): ground-truth layers.
void write_image(const std::string& path, const Image<float>& image, const std::string& description);
void write_image(const std::string& path, const Image<std::uint32_t>& image, const std::string& description);
void write_image(const std::string& path, const Image<std::uint8_t>& image);
// A picture for eyes only (overlays): PNG at zlib level 1, which writes a 6 Mpixel photo in half the time for
// files 8% larger.
void write_preview_image(const std::string& path, const Image<std::uint8_t>& image);
// Float values stored as 8 or 16-bit integers (0..1 scaled, clamped) or as 32-bit float.
void write_image(const std::string& path, const Image<float>& image, int bits);
// The sRGB transfer function applied, in place (values in 0..1): linear light made ready for 8/16-bit display.
void linear_to_srgb(Image<float>& image);
// The same for one value, clamped to 0..1 first.
float srgb_from_linear(float linear);

}  // namespace umbra::io
