#pragma once
// umbra-import-rpc's work: satellite images with RPC cameras as views, each with its crop offset and its
// acquisition time (given, or read from the product's metadata).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/views.hpp"

namespace umbra::sensor {

struct RpcImportOptions {
  std::vector<std::string> images;
  std::vector<std::string> geoms;  // one per image, or none: IMAGE with .geom, else the TIFF's RPC tag
  std::vector<std::string> times;  // one per image, or none: from the metadata where it has them
  bool rpc_of_image = false;       // the RPCs apply to the images' own pixels: no crop offset
};

struct RpcImport {
  std::vector<io::View> views;
  nlohmann::json report;  // per image: the RPC's file, the crop offset, the time and where it came from; warnings
};

// Throws umbra::UsageError for option counts that do not match the images or a --utc without a time of day,
// umbra::Error naming the file for anything unreadable.
RpcImport import_rpc_views(const RpcImportOptions& options);

}  // namespace umbra::sensor
