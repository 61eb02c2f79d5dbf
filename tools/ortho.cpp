// umbra-ortho: DSM and orthoimage GeoTIFFs of a georeferenced model over a UTM or geographic grid.
#include <iostream>

#include "core/error.hpp"
#include "common/tool_app.hpp"
#include "geo/geotiff.hpp"
#include "io/views.hpp"
#include "ortho/ortho.hpp"
#include "sensor/view_sensor.hpp"
#include "io/image.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-ortho",
                   "Looks straight down on a georeferenced model through a map grid and writes the DSM (float32 GeoTIFF, height\n"
                   "above the WGS84 ellipsoid of the highest surface per cell) and, from a real view, the orthoimage (the view's\n"
                   "pixel where it sees the cell's surface; nodata where it does not).");
  app.example("umbra-ortho --mesh demo-out/pyramid.ply --frame demo-out/pyramid-frame.json --cell 2 --dsm demo-out/pyramid-dsm.tif");
  app.example("umbra-ortho --mesh demo-out/giza-pyramid-registered.ply --frame demo-out/pyramid-frame.json --cell 1 \\\n"
              "      --views demo-out/giza-registered.jsonl --view img1.tif --ortho demo-out/giza-ortho1.tif");
  app.example("umbra-ortho --mesh demo-out/pyramid.ply --frame demo-out/pyramid-frame.json --cell 1 --dsm demo-out/giza-model-dsm.tif \\\n"
              "      --objects demo-out/giza-model-objects.tif");
  std::string mesh_path, frame_path, crs_name = "utm", dsm_path, objects_path, ortho_path, views_path, view_name;
  double cell = 1, nodata = -9999;
  int zone = 0;
  std::string hemisphere;
  app.add_option("--mesh", mesh_path, "the model")->required();
  app.add_option("--frame", frame_path, "its frame file (ENU)")->required();
  app.add_option("--crs", crs_name, "utm or geographic")->check(CLI::IsMember({"utm", "geographic"}));
  app.add_option("--zone", zone, "UTM zone (default: the frame origin's)")->check(CLI::Range(1, 60));
  app.add_option("--hemisphere", hemisphere, "UTM hemisphere with --zone: north or south")->check(CLI::IsMember({"north", "south"}));
  app.add_option("--cell", cell, "cell size: metres (utm) or degrees (geographic)")->check(CLI::PositiveNumber);
  app.add_option("--nodata", nodata, "value of cells without data");
  app.add_option("--dsm", dsm_path, "DSM GeoTIFF to write");
  app.add_option("--objects", objects_path, "GeoTIFF of the object seen from above per cell (object id + 1; umbra-eval-dsm)");
  auto* ortho_opt = app.add_option("--ortho", ortho_path, "orthoimage GeoTIFF to write (needs --views and --view)");
  auto* views_opt = app.add_option("--views", views_path, "views file with the source view")->needs(ortho_opt);
  auto* view_opt = app.add_option("--view", view_name, "name of the source view")->needs(ortho_opt);
  ortho_opt->needs(views_opt)->needs(view_opt);
  app.outputs({"--dsm", "--objects", "--ortho"});
  return app.run(argc, argv, [&] {
    using namespace umbra;
    if (dsm_path.empty() && ortho_path.empty() && objects_path.empty())
      throw UsageError("nothing to write: give --dsm, --objects and/or --ortho");
    const geo::Frame frame = geo::Frame::read(frame_path);
    if (!frame.georeferenced() || !frame.cartesian())
      fail(frame_path, "type", "products need a georeferenced Cartesian frame (enu or ecef); convert with umbra-georef");
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    auto mesh_centre = [&] {
      const auto [lo, hi] = mesh.bounds();
      return Eigen::Vector3d(0.5 * (lo + hi));
    };
    geo::Crs crs = geo::Crs::geographic();
    if (crs_name == "utm")
      crs = zone ? geo::Crs::utm(zone, hemisphere.empty() ? frame.geodetic_from_local({0, 0, 0}).lat_deg >= 0 : hemisphere == "north")
                 : geo::Crs::utm_for(frame.geodetic_from_local(mesh_centre()));
    const geo::MapGrid grid = ortho::grid_over(mesh, frame, crs, cell);

    std::unique_ptr<sensor::Sensor> source_sensor;
    Image<float> source_image;
    std::optional<ortho::Source> source;
    if (!ortho_path.empty()) {
      const io::View v = io::find_view(views_path, view_name);
      source_sensor = sensor::make_sensor(v, frame);
      source_image = io::to_gray(io::read_image_float(v.image));
      if (source_image.width != v.width() || source_image.height != v.height())
        fail(v.image, "", "image size differs from its camera's");
      source = ortho::Source{source_sensor.get(), &source_image};
    }
    const auto products = ortho::render_products(scene, mesh, frame, grid, source);
    if (!dsm_path.empty()) geo::write_geotiff(dsm_path, products.dsm, grid, nodata);
    if (!ortho_path.empty()) geo::write_geotiff(ortho_path, products.ortho, grid, nodata);
    if (!objects_path.empty()) {
      Image<float> objects(grid.width, grid.height, 1, NAN);
      for (std::size_t i = 0; i < objects.pixels.size(); ++i)
        if (const auto face = products.ids.pixels[i]) objects.pixels[i] = float(mesh.object_ids[face - 1] + 1);
      geo::write_geotiff(objects_path, objects, grid, nodata);
    }
    std::cout << nlohmann::json{{"crs", crs.name()}, {"epsg", crs.epsg()}, {"width", grid.width}, {"height", grid.height},
                                {"x0", grid.x0}, {"y0", grid.y0}, {"cell", grid.cell}, {"seconds", products.seconds},
                                {"cells_seen_by_source", products.cells_seen}, {"cells_hidden_from_source", products.cells_hidden}}
                     .dump()
              << std::endl;
  });
}
