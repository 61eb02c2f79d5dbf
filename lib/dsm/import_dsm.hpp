#pragma once
// umbra-import-dsm's work: a DSM GeoTIFF as a triangle mesh in the frame the user names (dsm/grid_mesh.hpp for
// the triangulation, dsm/holes.hpp for nodata, dsm/simplify.hpp for the optional simplification), with a report
// that checks the result against the raster: the mesh's height over every cell centre, cast vertically.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "dsm/dsm_raster.hpp"

namespace umbra::dsm {

struct ImportDsmOptions {
  std::string dsm_path;
  std::string output;      // binary PLY
  std::string frame_path;  // the output's frame (enu, utm or ecef), or
  std::string frame_out;   // an ENU frame at the DSM's centre, written here
  DsmReadOptions read;
  bool fill_holes = false;
  std::size_t fill_max_cells = 0;      // with fill_holes: fill holes up to this many cells (0: all)
  std::optional<double> wall_step_m;   // default: two cells' width
  double max_height_error_m = 0;       // > 0: simplify within this vertical error
  int simplify_tile_cells = 256;       // simplification in tiles of this many cells a side, in parallel (0: one piece)
};

// Writes the mesh (and the frame file) and returns the report. Throws umbra::Error on bad input; writes
// nothing then.
nlohmann::json import_dsm(const ImportDsmOptions& options);

}  // namespace umbra::dsm
