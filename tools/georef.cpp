// umbra-georef: meshes and views between frames (local ENU, UTM, ECEF), and frame files.
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "geo/frame.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-georef",
                   "Converts a mesh or a views file from one frame to another (frame files: enu, utm, ecef). Meshes convert\n"
                   "vertex by vertex in double; views need a rigid motion (enu/ecef on both sides). --to-enu-centre puts an\n"
                   "ENU origin at the centre of the mesh's bounds (on the ellipsoid height of that point) and writes its frame\n"
                   "file: the usual first step for a mesh in UTM or ECEF. With COLMAP: `colmap model_aligner` georeferences a\n"
                   "photo model (ECEF or ENU reference positions); umbra-import-colmap then umbra-georef takes it into the\n"
                   "scene's frame.");
  app.example("umbra-georef --from demo-out/pyramid-frame.json --to samples/frames/utm36n.json --mesh demo-out/pyramid.ply \\\n"
              "      -o demo-out/pyramid-utm.ply");
  app.example("umbra-georef --from samples/frames/utm36n.json --to-enu-centre --frame-out demo-out/pyramid-frame-back.json \\\n"
              "      --mesh demo-out/pyramid-utm.ply -o demo-out/pyramid-back.ply");
  std::string from_path, to_path, frame_out, mesh_path, views_path, output;
  bool to_enu_centre = false;
  app.add_option("--from", from_path, "frame file of the input")->required();
  auto* to = app.add_option("--to", to_path, "frame file of the output");
  app.add_flag("--to-enu-centre", to_enu_centre, "output in an ENU frame at the centre of the mesh")->excludes(to);
  app.add_option("--frame-out", frame_out, "write the output's frame file");
  auto* mesh_opt = app.add_option("--mesh", mesh_path, "mesh to convert");
  auto* views_opt = app.add_option("--views", views_path, "views file to convert")->excludes(mesh_opt);
  app.get_option("--to-enu-centre")->excludes(views_opt);
  app.add_option("-o,--output", output, "converted mesh (PLY) or views ('-' for stdout)")->required();
  app.outputs({"--frame-out", "-o"});
  return app.run(argc, argv, [&] {
    using namespace umbra;
    if (mesh_path.empty() == views_path.empty()) throw UsageError("give --mesh or --views");
    if (to_path.empty() && !to_enu_centre) throw UsageError("give --to or --to-enu-centre");
    const geo::Frame from = geo::Frame::read(from_path);
    if (!from.georeferenced()) fail(from_path, "type", "a local frame cannot be converted; georeference it first");
    if (!mesh_path.empty()) {
      mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
      geo::Frame target = geo::Frame::ecef();
      if (to_enu_centre) {
        const auto [lo, hi] = mesh.bounds();
        const geo::Geodetic centre = from.geodetic_from_local(0.5 * (lo + hi));
        target = geo::Frame::enu(centre);
      } else {
        target = geo::Frame::read(to_path);
        if (!target.georeferenced()) fail(to_path, "type", "the output frame must be georeferenced");
      }
      for (auto& v : mesh.vertices) v = geo::convert(from, target, v);
      mesh::write_ply(output, mesh);
      if (!frame_out.empty()) target.write(frame_out);
      summary("converted " + std::to_string(mesh.vertices.size()) + " vertices");
      return;
    }
    const geo::Frame target = geo::Frame::read(to_path);
    const auto motion = geo::rigid_between(from, target);
    if (!motion) throw Error("views move rigidly only between enu and ecef frames (UTM is a map projection)");
    std::vector<io::View> views = io::read_views(views_path);
    for (auto& v : views) {
      if (v.rpc) continue;  // an RPC maps geodetic positions itself: it does not depend on the scene's frame
      if (v.platform_camera) {
        // Orbits and ECEF ephemerides do not depend on the scene's frame; a flight line, scene samples and a
        // centre_on point are in its coordinates.
        const auto& pc = *v.platform_camera;
        const bool ecef = pc.platform.value("type", "") == "orbit" ||
                          (pc.platform.value("type", "") == "samples" && pc.platform.value("coordinates", "scene") == "ecef");
        if (!ecef || pc.centre_on)
          fail(views_path, v.name, "its platform (or centre_on) is in the scene's coordinates: umbra-georef does not "
                                   "convert platform files; give it in ECEF (an orbit or ECEF samples)");
        continue;
      }
      v.cam_from_world = v.cam_from_world * motion->inverse();
    }
    TextOutput out(output);
    io::write_views(out.stream(), views, output);
    out.commit();
    if (!frame_out.empty()) target.write(frame_out);
    summary("converted " + std::to_string(views.size()) + " views");
  });
}
