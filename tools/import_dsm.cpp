// umbra-import-dsm: a DSM GeoTIFF -> a triangle mesh (binary PLY) in a named frame, with a JSON report.
#include "common/tool_app.hpp"
#include "dsm/import_dsm.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-import-dsm",
                   "Reads a DSM (single-band GeoTIFF of heights, UTM or geographic WGS84, any sample type) and writes a mesh in the\n"
                   "frame you name: a vertex at every cell centre at exactly its height, corners shared by continuous neighbours,\n"
                   "vertical walls where neighbours differ by more than --wall-step, holes where there is no data (or filled).\n"
                   "The report gives the holes, the walls, and the mesh's height over every cell centre against the raster's.");
  app.example("umbra-import-dsm demo-out/pyramid-dsm.tif -o demo-out/pyramid-dsm-mesh.ply --frame demo-out/pyramid-frame.json \\\n"
              "      --report demo-out/pyramid-dsm-mesh.json");
  app.example("umbra-import-dsm demo-out/pyramid-dsm.tif -o demo-out/pyramid-dsm-filled.ply --frame-out demo-out/pyramid-dsm-frame.json \\\n"
              "      --fill-holes --wall-step 0.5");
  dsm::ImportDsmOptions o;
  std::string report_path;
  app.add_option("DSM", o.dsm_path, "DSM GeoTIFF")->required();
  app.add_option("-o,--output", o.output, "binary PLY to write")->required();
  auto* frame = app.add_option("--frame", o.frame_path, "frame file of the output (enu, utm or ecef)");
  app.add_option("--frame-out", o.frame_out, "instead: write an ENU frame at the DSM's centre here and use it")->excludes(frame);
  app.add_option("--report", report_path, "write the report (JSON) here; default stderr");
  app.add_flag("--fill-holes", o.fill_holes, "fill nodata holes with the smoothest surface meeting their edges (Laplace)");
  app.add_option("--fill-max-cells", o.fill_max_cells, "with --fill-holes: leave holes larger than this open (0: fill all)")
      ->needs(app.get_option("--fill-holes"));
  app.add_option("--wall-step", o.wall_step_m,
                              "height difference (m) between neighbours above which a vertical wall separates them\n"
                              "(default: two cells' width; 0: every cell a block)")->check(cli::NonNegativeNumber);
  app.add_option("--max-height-error", o.max_height_error_m,
                 "simplify (OpenMesh, quadric order) while every removed vertex stays within this\n"
                 "vertical distance (m) of the surface; walls and the open border are kept (0: no simplification)")
      ->check(cli::NonNegativeNumber);
  app.add_option("--simplify-tile", o.simplify_tile_cells,
                 "simplify in tiles of this many cells a side, in parallel, then the whole once more across the\n"
                 "seams (0: the whole at once)")
      ->check(cli::Range(0, 1 << 20));
  app.add_option("--geoid-undulation", o.read.geoid_undulation,
                 "heights above a geoid: the geoid's height above the WGS84 ellipsoid (m), added (default: none,\n"
                 "the heights are ellipsoidal)");
  app.add_option("--nodata", o.read.nodata, "a nodata value besides the file's GDAL_NODATA tag (for files without one)");
  app.outputs({"-o", "--frame-out", "--report"});
  return app.run(argc, argv, [&] {
    cli::write_report(report_path, dsm::import_dsm(o));
  });
}
