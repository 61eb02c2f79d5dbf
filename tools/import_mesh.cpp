// umbra-import-mesh: any mesh OpenMesh reads -> repaired triangle mesh as binary PLY, with a JSON report.
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "io/colmap_model.hpp"
#include "mesh/mesh.hpp"
#include "mesh/mesh_support.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-import-mesh",
                   "Reads a mesh (PLY ascii/binary, OBJ, OFF, STL), triangulates polygons, removes degenerate and duplicate faces\n"
                   "and unreferenced vertices, and writes a binary PLY whose face order is the item buffer's face index.\n"
                   "Per-face object ids come from a PLY face property 'object_id' or from OBJ groups.");
  app.example("umbra-import-mesh demo-out/scene/mesh.obj -o demo-out/mesh.ply --report demo-out/mesh-report.json");
  app.example("umbra-import-mesh demo-out/scene/mesh.obj -o demo-out/supported.ply --support demo-out/scene/sparse");
  std::string input, output, report_path;
  bool no_repair = false;
  app.add_option("MESH", input, "input mesh")->required();
  app.add_option("-o,--output", output, "binary PLY to write")->required();
  app.add_option("--report", report_path, "write the import and repair report (JSON) here; default stderr");
  app.add_flag("--no-repair", no_repair, "only triangulate, do not repair");
  std::string support_model;
  double support_factor = 4;
  app.add_option("--support", support_model,
                 "COLMAP model (in the mesh's frame) whose 3D points must support each face: faces farther than\n"
                 "--support-factor x the points' median spacing from every point are removed (MVS skins over sky)");
  app.add_option("--support-factor", support_factor, "support distance in point spacings")->check(cli::Range(0.5, 1000.0));
  app.outputs({"-o", "--report"});
  return app.run(argc, argv, [&] {
    umbra::mesh::ImportReport imported;
    umbra::mesh::TriangleMesh mesh = umbra::mesh::read_mesh(input, &imported);
    nlohmann::json report = {{"input", input}, {"import", imported.to_json()}};
    if (!no_repair) report["repair"] = umbra::mesh::repair_mesh(mesh).to_json();
    if (mesh.num_faces() == 0)
      umbra::fail(input, "", "no face is left after the repair: every one of the " + std::to_string(imported.triangles) +
                                 " triangles is degenerate (zero area) or a duplicate");
    if (!support_model.empty()) {
      const auto model = umbra::io::read_colmap_model(support_model);
      std::vector<Eigen::Vector3d> points;
      for (const auto& [id, p] : model.points3d) points.push_back(p.xyz);
      report["support"] = umbra::mesh::keep_supported_faces(mesh, points, support_factor).to_json();
      if (mesh.num_faces() == 0)
        umbra::fail(support_model, "", "no face of " + input + " lies near its points: is the model in the mesh's frame?");
    }
    const auto [lo, hi] = mesh.bounds();
    report["bounds"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
    report["faces"] = mesh.num_faces();
    report["vertices"] = mesh.vertices.size();
    umbra::mesh::write_ply(output, mesh);
    cli::write_report(report_path, report);
  });
}
