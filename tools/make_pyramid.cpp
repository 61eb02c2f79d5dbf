// umbra-make-pyramid: a square pyramid (or frustum) on a ground square, in the ENU frame of its base centre,
// with its frame file: the model of monuments like the Great Pyramid from their public figures.
#include <iostream>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "geo/frame.hpp"
#include "mesh/shapes.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-make-pyramid",
                   "Writes a square pyramid with its sides facing the cardinal directions (turned by --azimuth-deg), truncated\n"
                   "at --height when --slope-deg makes it taller, standing on a ground square, in the ENU frame of its base\n"
                   "centre (object 0: ground, 1: pyramid). The example is Khufu's from its public figures.");
  app.example("umbra-make-pyramid --lat 29.97917 --lon 31.13417 --base-height 75 --side 230.3 --height 138.5 \\\n"
              "      --slope-deg 51.84 --ground 700 -o demo-out/pyramid.ply --frame-out demo-out/pyramid-frame.json");
  double lat = 0, lon = 0, base_height = 0, side = 0, height = 0, slope_deg = 0, azimuth_deg = 0, ground = 0;
  int ground_cells = 8;
  std::string output, frame_out;
  app.add_option("--lat", lat, "latitude of the base centre (WGS84 degrees)")->required();
  app.add_option("--lon", lon, "longitude of the base centre (WGS84 degrees)")->required();
  app.add_option("--base-height", base_height, "height of the base above the WGS84 ellipsoid (m)")->required();
  app.add_option("--side", side, "side of the square base (m)")->required()->check(cli::PositiveNumber);
  app.add_option("--height", height, "height of the top (m)")->required()->check(cli::PositiveNumber);
  app.add_option("--slope-deg", slope_deg, "slope of the faces; when steeper than side and height give, the top is a "
                                           "platform (0: a pointed pyramid)")->check(cli::Range(0.0, 89.0));
  app.add_option("--azimuth-deg", azimuth_deg, "turn of the base from the cardinal directions, clockwise");
  app.add_option("--ground", ground, "side of the ground square around it (m), 0 for none")->check(cli::NonNegativeNumber);
  app.add_option("--ground-cells", ground_cells, "ground squares per side")->check(cli::Range(1, 1000));
  app.add_option("-o,--output", output, "mesh (binary PLY)")->required();
  app.add_option("--frame-out", frame_out, "frame file of the mesh's coordinates")->required();
  app.outputs({"-o", "--frame-out"});
  return app.run(argc, argv, [&] {
    if (ground > 0 && ground < side * 1.01) throw UsageError("--ground must be larger than --side");
    const auto pyramid = mesh::make_pyramid({side, height, slope_deg, azimuth_deg, ground, ground_cells});
    mesh::write_ply(output, pyramid.mesh);
    geo::Frame::enu({lat, lon, base_height}).write(frame_out);
    summary("pyramid: " + std::to_string(pyramid.mesh.num_faces()) + " faces, top platform " +
        std::to_string(pyramid.top_side) + " m");
  });
}
