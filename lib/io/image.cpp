#include "io/image.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <type_traits>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ctime>

#include <OpenImageIO/imageio.h>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/input_files.hpp"
#include "core/memory_budget.hpp"
#include "io/tiff_writer.hpp"

namespace umbra::io {

namespace {

// Empty (no DateTime tag) unless SOURCE_DATE_EPOCH asks for one (the reproducible-builds convention).
std::string reproducible_timestamp() {
  const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
  if (!epoch || !*epoch) return "";
  char* end = nullptr;
  const long long seconds = std::strtoll(epoch, &end, 10);
  if (*end != '\0' || seconds < 0) throw Error("SOURCE_DATE_EPOCH: expected whole seconds since 1970, got '" + std::string(epoch) + "'");
  const std::time_t t = std::time_t(seconds);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y:%m:%d %H:%M:%S", &utc);
  return text;
}

// Every read of an image goes through here: a path that is not a regular file (/dev/zero, a named pipe) is
// refused before a decoder blocks on it or reads it forever, and the file becomes an input of the run.
std::unique_ptr<OIIO::ImageInput> open_image_input(const std::string& path) {
  open_input(path, "an image");
  return OIIO::ImageInput::open(path);
}

template <typename T>
Image<T> read_as(const std::string& path, OIIO::TypeDesc type) {
  auto in = open_image_input(path);
  if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) fail(path, "", "the image has no pixels");
  check_memory(double(spec.width) * spec.height * spec.nchannels * sizeof(T),
               path + ": " + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " pixels");
  auto image = Image<T>::unfilled(spec.width, spec.height, spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, type, image.pixels.data()))
    fail(path, "", "cannot read image pixels: " + in->geterror());
  in->close();
  return image;
}

bool is_tiff(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".tif" || ext == ".tiff";
}

// TIFFs through libtiff (io/tiff_writer: tags that say what the samples are), every other format through OIIO.
template <typename T>
void write_as(const std::string& path, const Image<T>& image, OIIO::TypeDesc type, OIIO::TypeDesc stored,
              int png_compression = 6, const std::string& description = "", TiffSamples samples = TiffSamples::Data) {
  if (image.width <= 0 || image.height <= 0) fail(path, "", "refusing to write an empty image");
  if (is_tiff(path)) {
    if (stored == type) {
      write_tiff(path, image, TiffOptions{samples, description, reproducible_timestamp(), {}, {}});
      return;
    }
    if constexpr (std::is_same_v<T, float>) {
      write_tiff_quantised(path, image, stored == OIIO::TypeDesc::UINT8 ? 8 : 16,
                           TiffOptions{samples, "", reproducible_timestamp(), {}, {}});
      return;
    }
    fail(path, "", "no TIFF conversion from this sample type");
  }
  AtomicFile file(path);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) fail(path, "", "no image writer for this file name: " + OIIO::geterror());
  OIIO::ImageSpec spec(image.width, image.height, image.channels, stored);
  if (stored == OIIO::TypeDesc::UINT32 || stored == OIIO::TypeDesc::FLOAT) spec.attribute("compression", "zip");
  spec.attribute("png:compressionLevel", png_compression);
  // The same command must give the same bytes: a time only under SOURCE_DATE_EPOCH (OIIO's EXR writer stamps none).
  if (const std::string stamp = reproducible_timestamp(); !stamp.empty()) spec.attribute("DateTime", stamp);
  if (!description.empty()) spec.attribute("ImageDescription", description);
  // The image libraries' messages leave out the system's reason (a full disk, a size limit): errno keeps it.
  errno = 0;
  auto reason = [&] { return out->geterror() + system_reason(); };
  if (!out->open(file.temp_path().string(), spec)) fail(path, "", "cannot open for writing: " + reason());
  if (!out->write_image(type, image.pixels.data())) fail(path, "", "write failed: " + reason());
  if (!out->close()) fail(path, "", "close failed: " + reason());
  file.commit();
}

}  // namespace

Image<float> read_image_float(const std::string& path) { return read_as<float>(path, OIIO::TypeDesc::FLOAT); }
namespace {

template <typename Stored>
Image<float> read_native(const std::string& path, OIIO::TypeDesc type) {
  const Image<Stored> stored = read_as<Stored>(path, type);
  Image<float> values(stored.width, stored.height, stored.channels);
  std::transform(stored.pixels.begin(), stored.pixels.end(), values.pixels.begin(), [](Stored v) { return float(v); });
  return values;
}

}  // namespace

Image<float> read_image_values(const std::string& path) {
  OIIO::TypeDesc stored;
  {
    auto in = open_image_input(path);
    if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
    stored = in->spec().format;
  }
  // Read in the stored type (OIIO converts nothing then) and convert here: OIIO would scale integers to 0..1.
  switch (stored.basetype) {
    case OIIO::TypeDesc::UINT8: return read_native<std::uint8_t>(path, stored);
    case OIIO::TypeDesc::INT8: return read_native<std::int8_t>(path, stored);
    case OIIO::TypeDesc::UINT16: return read_native<std::uint16_t>(path, stored);
    case OIIO::TypeDesc::INT16: return read_native<std::int16_t>(path, stored);
    case OIIO::TypeDesc::UINT32: return read_native<std::uint32_t>(path, stored);
    case OIIO::TypeDesc::INT32: return read_native<std::int32_t>(path, stored);
    case OIIO::TypeDesc::DOUBLE: return read_native<double>(path, stored);
    default: return read_image_float(path);  // float and half: as stored
  }
}

Image<std::uint32_t> read_image_u32(const std::string& path) {
  {
    auto in = open_image_input(path);
    if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
    if (in->spec().format != OIIO::TypeDesc::UINT32) fail(path, "", "expected 32-bit integer pixels (an item buffer)");
  }
  return read_as<std::uint32_t>(path, OIIO::TypeDesc::UINT32);
}
Image<std::uint8_t> read_image_u8(const std::string& path) { return read_as<std::uint8_t>(path, OIIO::TypeDesc::UINT8); }


Image<std::uint8_t> read_image_preview(const std::string& path, std::optional<double> nodata) {
  {
    auto in = open_image_input(path);
    if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
    if (in->spec().format == OIIO::TypeDesc::UINT8) return read_image_u8(path);
  }
  Image<float> image = read_image_float(path);
  if (nodata)
    for (float& v : image.pixels)
      if (v == float(*nodata)) v = NAN;
  // Satellite radiances and 16-bit photos: stretch the 0.5-99.5 percentile range of the values to 0..255.
  std::vector<float> values;
  for (const float v : image.pixels)
    if (std::isfinite(v)) values.push_back(v);
  if (values.empty()) return Image<std::uint8_t>(image.width, image.height, image.channels, 0);  // nothing to show
  auto percentile = [&](double q) {
    const auto at = values.begin() + std::ptrdiff_t(q * double(values.size() - 1));
    std::nth_element(values.begin(), at, values.end());
    return *at;
  };
  const float lo = percentile(0.005), hi = std::max(percentile(0.995), lo + 1e-6f);
  Image<std::uint8_t> out(image.width, image.height, image.channels);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float v = std::isfinite(image.pixels[i]) ? (image.pixels[i] - lo) / (hi - lo) : 0.f;
    out.pixels[i] = std::uint8_t(std::lround(255 * std::clamp(v, 0.f, 1.f)));
  }
  return out;
}

bool is_8bit(const std::string& path) {
  auto in = open_image_input(path);
  if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
  return in->spec().format == OIIO::TypeDesc::UINT8;
}

void srgb_to_linear(Image<float>& image) {
  for (auto& v : image.pixels) v = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float srgb_from_linear(float linear) {
  const float c = std::clamp(linear, 0.f, 1.f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1 / 2.4f) - 0.055f;
}

void linear_to_srgb(Image<float>& image) {
  for (auto& v : image.pixels)
    if (std::isfinite(v)) v = srgb_from_linear(v);
}

Image<float> read_image_linear(const std::string& path, const std::string& encoding, bool* decoded) {
  if (encoding != "auto" && encoding != "srgb" && encoding != "linear")
    fail(path, "", "encoding must be auto, srgb or linear, got '" + encoding + "'");
  Image<float> image = read_image_float(path);
  const bool decode = encoding == "srgb" || (encoding == "auto" && is_8bit(path));
  if (decode) srgb_to_linear(image);
  if (decoded) *decoded = decode;
  return image;
}

std::pair<int, int> image_size(const std::string& path) {
  auto in = open_image_input(path);
  if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
  return {in->spec().width, in->spec().height};
}

int integer_bits(const std::string& path) {
  auto in = open_image_input(path);
  if (!in) fail(path, "", "cannot read image: " + OIIO::geterror());
  const auto base = in->spec().format.basetype;
  if (base == OIIO::TypeDesc::UINT8 || base == OIIO::TypeDesc::INT8) return 8;
  if (base == OIIO::TypeDesc::UINT16 || base == OIIO::TypeDesc::INT16) return 16;
  if (base == OIIO::TypeDesc::UINT32 || base == OIIO::TypeDesc::INT32) return 32;
  return 0;
}

Image<float> to_gray(const Image<float>& image) {
  if (image.channels == 1) return image;
  Image<float> gray(image.width, image.height, 1);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      gray.at(x, y) = image.channels >= 3
                          ? 0.2126f * image.at(x, y, 0) + 0.7152f * image.at(x, y, 1) + 0.0722f * image.at(x, y, 2)
                          : image.at(x, y, 0);
  return gray;
}

void write_image(const std::string& path, const Image<float>& image) {
  write_as(path, image, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT);
}
void write_image(const std::string& path, const Image<float>& image, const std::string& description) {
  write_as(path, image, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::FLOAT, 6, description);
}
void write_image(const std::string& path, const Image<std::uint32_t>& image, const std::string& description) {
  write_as(path, image, OIIO::TypeDesc::UINT32, OIIO::TypeDesc::UINT32, 6, description);
}
void write_image(const std::string& path, const Image<std::uint32_t>& image) {
  write_as(path, image, OIIO::TypeDesc::UINT32, OIIO::TypeDesc::UINT32);
}
void write_image(const std::string& path, const Image<double>& image) {
  write_as(path, image, OIIO::TypeDesc::DOUBLE, OIIO::TypeDesc::DOUBLE);
}
void write_image(const std::string& path, const Image<std::uint8_t>& image) {
  write_as(path, image, OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT8);
}

void write_preview_image(const std::string& path, const Image<std::uint8_t>& image) {
  write_as(path, image, OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT8, 1);
}
void write_image(const std::string& path, const Image<float>& image, int bits) {
  if (bits != 8 && bits != 16 && bits != 32) fail(path, "", "bits must be 8, 16 or 32, got " + std::to_string(bits));
  // OpenImageIO clamps 0..1 to the integer range.
  const auto stored = bits == 8 ? OIIO::TypeDesc::UINT8 : bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
  write_as(path, image, OIIO::TypeDesc::FLOAT, stored, 6, "", TiffSamples::Picture);
}

}  // namespace umbra::io
