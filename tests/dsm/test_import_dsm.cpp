#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "dsm/import_dsm.hpp"
#include "geo/geotiff.hpp"
#include "mesh/mesh.hpp"
#include "ortho/ortho.hpp"
#include "test_data.hpp"

using namespace umbra;

namespace {

// Terraces 3 m high every 20 m eastwards on a slope northwards, a 15 m block, and two nodata holes (one inside,
// one on the edge), in UTM 36N at Giza, 1 m cells.
geo::MapGrid terraced_grid() {
  geo::MapGrid grid;
  grid.crs = geo::Crs::utm(36, true);
  grid.x0 = 320000;
  grid.y0 = 3318400;
  grid.cell = 1;
  grid.width = 90;
  grid.height = 70;
  return grid;
}

Image<float> terraced_heights(const geo::MapGrid& grid) {
  Image<float> heights(grid.width, grid.height, 1);
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      const double block = (i >= 55 && i < 70 && j >= 20 && j < 35) ? 15 : 0;
      heights.at(i, j) = float(60 + 3 * std::floor(i / 20.0) + 0.1 * (grid.height - j) + block);
    }
  for (int j = 40; j < 46; ++j)
    for (int i = 10; i < 18; ++i) heights.at(i, j) = NAN;  // 48 cells inside
  for (int j = 0; j < 3; ++j)
    for (int i = 80; i < 90; ++i) heights.at(i, j) = NAN;  // 30 cells on the edge
  return heights;
}

struct RoundTrip {
  nlohmann::json report;
  Image<float> again;  // umbra-ortho's DSM of the mesh on the same grid
};

RoundTrip round_trip(const std::filesystem::path& dir, const std::string& name, dsm::ImportDsmOptions options) {
  const geo::MapGrid grid = terraced_grid();
  const std::string dsm_path = (dir / "terraces.tif").string();
  geo::write_geotiff(dsm_path, terraced_heights(grid), grid, -9999);
  options.dsm_path = dsm_path;
  options.output = (dir / (name + ".ply")).string();
  options.frame_out = (dir / (name + "-frame.json")).string();
  RoundTrip out;
  out.report = dsm::import_dsm(options);
  const mesh::TriangleMesh mesh = mesh::read_mesh(options.output);
  const raycast::Scene scene(mesh);
  const geo::Frame frame = geo::Frame::read(options.frame_out);
  out.again = ortho::render_products(scene, mesh, frame, geo::read_geotiff_info(dsm_path).grid, std::nullopt).dsm;
  return out;
}

std::vector<double> errors_where_data(const Image<float>& reference, const Image<float>& again, std::size_t* holes_with_height) {
  std::vector<double> errors;
  *holes_with_height = 0;
  for (std::size_t k = 0; k < reference.pixels.size(); ++k) {
    if (std::isnan(reference.pixels[k])) {
      *holes_with_height += std::isfinite(again.pixels[k]);
      continue;
    }
    errors.push_back(std::isfinite(again.pixels[k]) ? std::abs(again.pixels[k] - reference.pixels[k]) : INFINITY);
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

}  // namespace

TEST_CASE("DSM GeoTIFF -> mesh -> umbra-ortho on the same grid gives the same heights; holes stay open", "[dsm]") {
  const auto dir = scratch_dir("import_dsm");
  const auto result = round_trip(dir, "open", {});
  const Image<float> reference = terraced_heights(terraced_grid());
  std::size_t holes_with_height = 0;
  const auto errors = errors_where_data(reference, result.again, &holes_with_height);
  INFO(result.report.dump());
  CHECK(errors[errors.size() / 2] < 0.02);  // the bound on the median
  CHECK(errors.back() < 1e-3);              // every cell centre is a vertex: float rounding only
  CHECK(holes_with_height == 0);
  CHECK(result.report["holes"]["holes"] == 2);
  CHECK(result.report["holes"]["cells"] == 48 + 30);
  CHECK(result.report["holes"]["largest"][0]["touches_border"] == false);
  CHECK(result.report["walls"]["cell_edges"].get<int>() > 0);  // terrace steps of 3 m > 2 cells' 2 m, the block
  CHECK(result.report["height_check"]["max_abs_error_m"].get<double>() < 1e-3);
}

TEST_CASE("DSM import: holes filled on request, and simplification within its stated bound", "[dsm]") {
  const auto dir = scratch_dir("import_dsm_filled");
  dsm::ImportDsmOptions options;
  options.fill_holes = true;
  options.max_height_error_m = 0.05;
  const auto result = round_trip(dir, "filled", options);
  INFO(result.report.dump());
  const Image<float> reference = terraced_heights(terraced_grid());
  std::size_t holes_with_height = 0;
  const auto errors = errors_where_data(reference, result.again, &holes_with_height);
  CHECK(holes_with_height == 48 + 30);
  CHECK(result.report["holes"]["filled_cells"] == 48 + 30);
  CHECK(errors[errors.size() / 2] < 0.02);
  CHECK(errors.back() <= 0.05 + 1e-3);
  CHECK(result.report["simplification"]["faces_after"].get<double>() <
        0.2 * result.report["simplification"]["faces_before"].get<double>());
  CHECK(result.report["height_check"]["max_abs_error_m"].get<double>() <= 0.05 + 1e-3);
}

TEST_CASE("DSM import refuses what it cannot read right and writes nothing", "[dsm]") {
  const auto dir = scratch_dir("import_dsm_bad");
  const geo::MapGrid grid = terraced_grid();
  Image<float> all_nodata(grid.width, grid.height, 1, NAN);
  const std::string empty = (dir / "empty.tif").string();
  geo::write_geotiff(empty, all_nodata, grid, -9999);
  dsm::ImportDsmOptions options;
  options.dsm_path = empty;
  options.output = (dir / "out.ply").string();
  options.frame_out = (dir / "frame.json").string();
  CHECK_THROWS_WITH(dsm::import_dsm(options), Catch::Contains("no cell has a height"));
  // A height no place on Earth has: an unnamed nodata value.
  Image<float> srtm = terraced_heights(grid);
  srtm.at(3, 4) = -32768;
  const std::string unnamed = (dir / "unnamed.tif").string();
  geo::write_geotiff(unnamed, srtm, grid, -9999);
  options.dsm_path = unnamed;
  CHECK_THROWS_WITH(dsm::import_dsm(options), Catch::Contains("cell (3, 4)") && Catch::Contains("--nodata -32768"));
  options.read.nodata = -32768;
  CHECK_NOTHROW(dsm::import_dsm(options));
  CHECK(std::filesystem::exists(options.output));
  std::filesystem::remove(options.output);
  std::filesystem::remove(options.frame_out);
  options.read.nodata.reset();
  CHECK_THROWS(dsm::import_dsm(options));
  CHECK_FALSE(std::filesystem::exists(options.output));
  CHECK_FALSE(std::filesystem::exists(options.frame_out));
}
