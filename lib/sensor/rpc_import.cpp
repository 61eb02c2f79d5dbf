#include "sensor/rpc_import.hpp"

#include <cmath>
#include <filesystem>

#include "camera/rpc.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"
#include "sun/acquisition_time.hpp"
#include "sun/sun.hpp"

namespace umbra::sensor {

namespace {

void check_counts(const RpcImportOptions& o) {
  if (!o.geoms.empty() && o.geoms.size() != o.images.size()) throw UsageError("--geom: give one per image or none");
  if (!o.times.empty() && o.times.size() != o.images.size()) throw UsageError("--utc: give one per image or none");
  // A date alone would put the sun wherever midnight has it: the time of day and the zone are required.
  for (const auto& t : o.times) try {
      sun::parse_time(t);
    } catch (const Error& e) {
      throw UsageError("--utc " + t + ": an acquisition time needs the date, the time of day and the zone "
                       "(2013-02-08T08:36:09.1Z); " + e.what());
    }
}

camera::RpcCoefficients rpc_of(const std::string& image, const std::string& given_geom, nlohmann::json& entry) {
  const std::string geom = given_geom.empty() ? std::filesystem::path(image).replace_extension(".geom").string() : given_geom;
  if (std::filesystem::exists(geom)) {
    entry["rpc"] = geom;
    return camera::read_ossim_geom(geom);
  }
  if (!given_geom.empty()) fail(geom, "", "RPC file not found");
  const auto rpc = geo::read_tiff_rpc(image);
  if (!rpc) fail(image, "", "no RPC: neither " + geom + " nor an RPC tag in the TIFF");
  entry["rpc"] = image + " (RPCCoefficientTag)";
  return *rpc;
}

// Seconds between two times (both parsed), for the check of a given time against the metadata's.
double seconds_between(const std::string& a, const std::string& b) {
  auto seconds_of = [](const sun::UtcTime& t) {
    // Days from a civil date (Howard Hinnant's algorithm): enough for differences.
    const int y = t.month <= 2 ? t.year - 1 : t.year;
    const int era = (y >= 0 ? y : y - 399) / 400, yoe = y - era * 400;
    const int doy = (153 * (t.month + (t.month > 2 ? -3 : 9)) + 2) / 5 + t.day - 1;
    const double days = era * 146097.0 + yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return days * 86400 + t.hour * 3600 + t.minute * 60 + t.second;
  };
  return std::abs(seconds_of(sun::parse_time(a)) - seconds_of(sun::parse_time(b)));
}

// The view's time: given, or the metadata's; a given one that disagrees with the metadata is a warning.
void set_time(io::View& view, const std::string& image, const std::string& given, nlohmann::json& entry,
              nlohmann::json& warnings) {
  const auto found = sun::acquisition_time(geo::read_gdal_metadata(image), std::filesystem::path(image).filename().string(), image);
  if (!given.empty()) {
    view.utc_time = given;
    entry["utc_time"] = given;
    entry["time_source"] = "--utc";
    if (found && seconds_between(given, found->utc) > 1) {
      const std::string w = image + ": --utc " + given + " differs from the product's " + found->utc + " (" +
                            found->source + ") by " + shown(seconds_between(given, found->utc)) + " s";
      log("warning: " + w);
      warnings.push_back(w);
    }
    return;
  }
  if (!found) {
    entry["time_source"] = nullptr;
    return;
  }
  view.utc_time = found->utc;
  entry["utc_time"] = found->utc;
  entry["time_source"] = found->source;
}

}  // namespace

RpcImport import_rpc_views(const RpcImportOptions& o) {
  check_counts(o);
  RpcImport out;
  nlohmann::json images = nlohmann::json::array(), warnings = nlohmann::json::array();
  for (std::size_t i = 0; i < o.images.size(); ++i) {
    const std::string& image = o.images[i];
    if (!std::filesystem::exists(image)) fail(image, "", "image not found");
    nlohmann::json entry = {{"image", image}};
    const camera::RpcCoefficients rpc = rpc_of(image, o.geoms.empty() ? "" : o.geoms[i], entry);
    const auto [width, height] = io::image_size(image);
    Eigen::Vector2d offset(0, 0);
    if (!o.rpc_of_image) try {
        offset = geo::sensor_crop_offset(image);
      } catch (const Error& e) {
        throw Error(std::string(e.what()) + " (if its RPC already applies to this image's own pixels, as for a whole "
                    "product or a re-based crop, say so with --rpc-of-image)");
      }
    entry["crop_offset"] = {offset.x(), offset.y()};
    io::View view{std::filesystem::path(image).filename().string(), image, std::nullopt, Rigid3{},
                  camera::RpcCamera(rpc, width, height, offset, true), {0, 0}, std::nullopt, std::nullopt};
    set_time(view, image, o.times.empty() ? "" : o.times[i], entry, warnings);
    entry["name"] = view.name;
    images.push_back(entry);
    out.views.push_back(view);
  }
  out.report = {{"images", images}, {"warnings", warnings}};
  return out;
}

}  // namespace umbra::sensor
