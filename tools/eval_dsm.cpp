// umbra-eval-dsm: an estimated DSM scored against the model's, after registration (eval/dsm_score.hpp).
#include <cmath>

#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "eval/dsm_score.hpp"
#include "eval/error_map.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"
#include "mesh/mesh.hpp"

using namespace umbra;

namespace {

// A GeoTIFF's heights with its nodata value as NaN.
Image<float> read_heights(const std::string& path, const geo::GeoRasterInfo& info) {
  Image<float> image = io::read_image_values(path);  // an integer DSM holds metres, not 0..1
  if (image.channels != 1) fail(path, "", "expected one band (heights), found " + std::to_string(image.channels));
  if (info.nodata)
    for (float& v : image.pixels)
      if (v == float(*info.nodata)) v = NAN;
  return image;
}

void check_same_grid(const std::string& path, const geo::MapGrid& grid, const std::string& reference_path,
                     const geo::MapGrid& reference) {
  const double tolerance = 1e-6 * reference.cell;
  if (grid.crs.epsg() != reference.crs.epsg())
    fail(path, "ProjectedCSTypeGeoKey", "EPSG " + std::to_string(grid.crs.epsg()) + ", the reference " + reference_path +
                                            " is in EPSG " + std::to_string(reference.crs.epsg()));
  if (std::abs(grid.cell - reference.cell) > tolerance || std::abs(grid.x0 - reference.x0) > tolerance ||
      std::abs(grid.y0 - reference.y0) > tolerance || grid.width != reference.width || grid.height != reference.height)
    fail(path, "ModelTiepoint", "not on the reference's grid (" + reference_path +
                                    "); write the estimate with umbra-triangulate --like REFERENCE or warp it onto it");
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-eval-dsm",
                   "Scores an estimated DSM against the model's (umbra-ortho --dsm) on the same grid, as the DFC2019 and s2p\n"
                   "evaluations do: the estimate is first registered by the whole-cell horizontal shift (within --max-shift)\n"
                   "and vertical offset that fit best, then MAE, RMSE, NMAD, median error and completeness (share of the\n"
                   "reference's cells within 0.5, 1, 2 m) overall and, with the model's object raster (umbra-ortho --objects),\n"
                   "per object. Report on stdout (JSON); optional signed error map (GeoTIFF) and preview (PNG: blue below,\n"
                   "red above, magenta missing).");
  app.example("umbra-eval-dsm --reference demo-out/giza-model-dsm.tif --estimate demo-out/giza-sgbm-dsm.tif \\\n"
              "      --objects demo-out/giza-model-objects.tif --preview demo-out/giza-sgbm-dsm-error.png");
  std::string reference_path, estimate_path, objects_path, mesh_path, error_path, preview_path, report_path;
  eval::DsmScoreOptions options;
  bool no_vertical = false;
  double full_scale = 2;
  app.add_option("--reference", reference_path, "the model's DSM (GeoTIFF)")->required();
  app.add_option("--estimate", estimate_path, "the estimated DSM on the same grid (GeoTIFF)")->required();
  app.add_option("--objects", objects_path, "the model's objects on the grid (umbra-ortho --objects): scores per object");
  app.add_option("--mesh", mesh_path, "the model, to name its objects");
  app.add_option("--max-shift", options.max_shift_cells, "horizontal registration radius (cells; 0: none)")->check(cli::Range(0, 50));
  app.add_flag("--no-vertical-shift", no_vertical, "no vertical registration");
  app.add_option("--thresholds", options.thresholds, "completeness thresholds (m)")->check(cli::PositiveNumber);
  app.add_option("--error-map", error_path, "registered estimate - reference (float32 GeoTIFF)");
  app.add_option("--preview", preview_path, "the error map to look at (PNG)");
  app.add_option("--full-scale", full_scale, "preview: error shown at full colour (m)")->check(cli::PositiveNumber);
  app.add_option("-o,--output", report_path, "report file (JSON; default stdout)");
  app.outputs({"--error-map", "--preview", "-o"});
  return app.run(argc, argv, [&] {
    options.vertical_shift = !no_vertical;
    const auto reference_info = geo::read_geotiff_info(reference_path);
    const auto estimate_info = geo::read_geotiff_info(estimate_path);
    check_same_grid(estimate_path, estimate_info.grid, reference_path, reference_info.grid);
    const Image<float> reference = read_heights(reference_path, reference_info);
    const Image<float> estimate = read_heights(estimate_path, estimate_info);
    Image<std::uint32_t> objects;
    if (!objects_path.empty()) {
      check_same_grid(objects_path, geo::read_geotiff_info(objects_path).grid, reference_path, reference_info.grid);
      if (io::integer_bits(objects_path) == 32) {
        objects = io::read_image_u32(objects_path);
      } else {  // written before the layer was uint32: float ids, NaN or nodata where no model
        const Image<float> ids = io::read_image_values(objects_path);
        objects = Image<std::uint32_t>(ids.width, ids.height, 1, 0);
        for (std::size_t i = 0; i < ids.pixels.size(); ++i)
          objects.pixels[i] = std::isfinite(ids.pixels[i]) && ids.pixels[i] > 0 ? std::uint32_t(std::lround(ids.pixels[i])) : 0;
      }
    }
    const std::vector<std::string> names = mesh_path.empty() ? std::vector<std::string>() : mesh::read_mesh(mesh_path).object_names;
    const auto score = eval::score_dsm(reference, estimate, objects, options);
    if (!error_path.empty()) geo::write_geotiff(error_path, score.error, reference_info.grid, -9999);
    if (!preview_path.empty())
      io::write_image(preview_path, eval::error_colours(score.error, [&](int x, int y) {
        return std::isfinite(reference.at(x, y));
      }, full_scale, true));
    nlohmann::json report = score.to_json(names);
    report["cell_m"] = reference_info.grid.cell;
    report["registration"]["shift_m"] = {score.shift_x * reference_info.grid.cell, -score.shift_y * reference_info.grid.cell};
    report["estimate"] = estimate_path;
    if (report_path.empty()) cli::print_line(report);
    else cli::write_report(report_path, report);
  });
}
