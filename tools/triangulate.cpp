// umbra-triangulate: what a stereo algorithm's disparity map says about the scene, as a DSM on the model's grid
// (triangulate/disparity_points.hpp), through the cameras the algorithm was given.
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "geo/geotiff.hpp"
#include "io/image.hpp"
#include "sensor/view_sensor.hpp"
#include "triangulate/disparity_points.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-triangulate",
                   "Turns a disparity map of a pair (left x matches right x - d; --axis y: y - d) into scene points, each the\n"
                   "midpoint of its two rays' closest approach, and writes them as a DSM (median height per cell) on the grid of\n"
                   "--like (the model's DSM, so umbra-eval-dsm can score it). The rays come from the views' nominal cameras:\n"
                   "the platform and detector errors the images were rendered with are what an algorithm does not know\n"
                   "(--known-errors gives it them). Report on stdout (JSON).");
  app.example("umbra-triangulate --views demo-out/giza-pair.jsonl --left giza-left --right giza-right \\\n"
              "      --frame demo-out/pyramid-frame.json --disparity demo-out/giza-pair-sgbm.tif \\\n"
              "      --like demo-out/giza-model-dsm.tif -o demo-out/giza-sgbm-dsm.tif");
  cli::SceneOptions scene;
  std::string left_name, right_name, disparity_path, like_path, output, axis = "x";
  triangulate::TriangulationOptions options;
  bool known_errors = false;
  double nodata = -9999;
  scene.add_views(app, true, "views file with the pair");
  scene.add_frame(app, "the scene's frame file (georeferenced: ENU or ECEF)")->required();
  app.add_option("--left", left_name, "the left (reference) view: the disparity map's pixels")->required();
  app.add_option("--right", right_name, "the right view")->required();
  app.add_option("--disparity", disparity_path, "the disparity map (float TIFF, NaN where unmatched)")->required();
  app.add_option("--axis", axis, "x: disparity along rows; y: along columns (an along-track pushbroom pair)")
      ->check(cli::IsMember({"x", "y"}));
  app.add_option("--max-miss", options.max_miss_pixels, "drop matches whose rays pass farther apart (left pixels)")
      ->check(cli::PositiveNumber);
  app.add_flag("--known-errors", known_errors, "triangulate with the errors the views' sensors were rendered with");
  app.add_option("--like", like_path, "GeoTIFF whose grid the DSM takes (the model's DSM)")->required();
  app.add_option("--nodata", nodata, "value of cells without a point");
  app.add_option("-o,--output", output, "the DSM (float32 GeoTIFF)")->required();
  app.outputs({"-o"});
  return app.run(argc, argv, [&] {
    options.along_rows = axis == "y";
    const auto frame = scene.read_frame();
    if (!frame->georeferenced() || !frame->cartesian())
      fail(scene.frame_path, "type", "a DSM needs a georeferenced Cartesian frame (enu or ecef)");
    const auto views = io::read_views(scene.views_path);
    const auto errors = known_errors ? sensor::SensorErrors::AsGiven : sensor::SensorErrors::None;
    const auto left = sensor::make_sensor(io::pick_view(views, scene.views_path, left_name, "--left"), frame, errors);
    const auto right = sensor::make_sensor(io::pick_view(views, scene.views_path, right_name, "--right"), frame, errors);
    const Image<float> disparity = io::read_image_float(disparity_path);
    if (disparity.width != left->width() || disparity.height != left->height() || disparity.channels != 1)
      fail(disparity_path, "", std::to_string(disparity.width) + " x " + std::to_string(disparity.height) + " x " +
                                   std::to_string(disparity.channels) + ", expected one band of the left view's size " +
                                   std::to_string(left->width()) + " x " + std::to_string(left->height()));
    const auto grid = geo::read_geotiff_info(like_path).grid;
    const auto points = triangulate::triangulate_disparity(disparity, *left, *right, options);
    const auto dsm = triangulate::rasterise_points(points.points, *frame, grid);
    geo::write_geotiff(output, dsm.dsm, grid, nodata);
    std::size_t cells = 0;
    for (float v : dsm.dsm.pixels) cells += std::isfinite(v);
    cli::print_line({{"matches", points.matches}, {"points", points.points.size()}, {"outside_right", points.outside},
                     {"rays_missed", points.missed}, {"rays_parallel", points.parallel},
                     {"median_miss_px", points.median_miss_pixels}, {"points_in_grid", dsm.in_grid},
                     {"cells", cells}, {"grid_cells", grid.width * grid.height}, {"output", output}});
  });
}
