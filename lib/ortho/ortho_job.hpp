#pragma once
// umbra-ortho's work: the grid (over the model, over given bounds, or that of an existing GeoTIFF so that
// products line up cell for cell with other data), the products, and the files.
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace umbra::ortho {

struct OrthoOptions {
  std::string mesh_path, frame_path;
  // The grid: like an existing GeoTIFF, or in a CRS ("utm", optionally with zone and hemisphere, or
  // "geographic") over the given bounds (xmin, ymin, xmax, ymax) or the model's footprint, with cells of `cell`.
  std::string like_path;
  std::string crs = "utm";
  int zone = 0;
  std::string hemisphere;  // with zone: "north" or "south"; default the frame origin's
  std::optional<std::array<double, 4>> bounds;
  double cell = 1;
  double nodata = -9999;
  std::string dsm_path, objects_path, ortho_path;  // what to write (at least one)
  std::string views_path, view_name;               // the source view of the orthoimage
};

// Writes the products asked for; returns the report (the grid, timings, cells seen by the source).
nlohmann::json run_ortho(const OrthoOptions& options);

}  // namespace umbra::ortho
