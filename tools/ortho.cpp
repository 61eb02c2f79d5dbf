// umbra-ortho: DSM and orthoimage GeoTIFFs of a georeferenced model over a UTM or geographic grid.
#include <iostream>

#include "common/tool_app.hpp"
#include "ortho/ortho_job.hpp"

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
  app.example("umbra-ortho --mesh demo-out/pyramid.ply --frame demo-out/pyramid-frame.json --like demo-out/pyramid-dsm.tif \\\n"
              "      --objects demo-out/pyramid-objects.tif");
  ortho::OrthoOptions o;
  std::vector<double> bounds;
  app.add_option("--mesh", o.mesh_path, "the model")->required();
  app.add_option("--frame", o.frame_path, "its frame file (ENU)")->required();
  auto* like = app.add_option("--like", o.like_path, "use the grid of this GeoTIFF (CRS, corner, cell, size): products line up\n"
                                                     "cell for cell with it (a DSM to compare, another product)");
  app.add_option("--crs", o.crs, "utm or geographic")->check(cli::IsMember({"utm", "geographic"}))->excludes(like);
  app.add_option("--zone", o.zone, "UTM zone (default: the frame origin's)")->check(cli::Range(1, 60))->excludes(like);
  app.add_option("--hemisphere", o.hemisphere, "UTM hemisphere with --zone: north or south")
      ->check(cli::IsMember({"north", "south"}))->excludes(like);
  app.add_option("--bounds", bounds, "grid over XMIN YMIN XMAX YMAX (units of the CRS) instead of the model's footprint")
      ->expected(4)->excludes(like);
  app.add_option("--cell", o.cell, "cell size: metres (utm) or degrees (geographic)")->check(cli::PositiveNumber)->excludes(like);
  app.add_option("--nodata", o.nodata, "value of cells without data");
  app.add_option("--dsm", o.dsm_path, "DSM GeoTIFF to write");
  app.add_option("--objects", o.objects_path, "GeoTIFF of the object seen from above per cell (object id + 1; umbra-eval-dsm)");
  auto* ortho_opt = app.add_option("--ortho", o.ortho_path, "orthoimage GeoTIFF to write (needs --views and --view)");
  auto* views_opt = app.add_option("--views", o.views_path, "views file with the source view")->needs(ortho_opt);
  auto* view_opt = app.add_option("--view", o.view_name, "name of the source view")->needs(ortho_opt);
  ortho_opt->needs(views_opt)->needs(view_opt);
  app.outputs({"--dsm", "--objects", "--ortho"});
  return app.run(argc, argv, [&] {
    if (!bounds.empty()) o.bounds = std::array<double, 4>{bounds[0], bounds[1], bounds[2], bounds[3]};
    std::cout << ortho::run_ortho(o).dump() << std::endl;
  });
}
