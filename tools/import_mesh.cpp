// umbra-import-mesh: any mesh OpenMesh reads -> repaired triangle mesh as binary PLY, with a JSON report.
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/tool.hpp"
#include "mesh/mesh.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Reads a mesh (PLY ascii/binary, OBJ, OFF, STL), triangulates polygons, removes degenerate and duplicate faces\n"
      "and unreferenced vertices, and writes a binary PLY whose face order is the item buffer's face index.\n"
      "Per-face object ids come from a PLY face property 'object_id' or from OBJ groups.\n"
      "Example:\n"
      "  umbra-import-mesh scene.obj -o scene.ply --report repair.json",
      "umbra-import-mesh"};
  std::string input, output, report_path;
  bool no_repair = false;
  app.add_option("MESH", input, "input mesh")->required();
  app.add_option("-o,--output", output, "binary PLY to write")->required();
  app.add_option("--report", report_path, "write the import and repair report (JSON) here; default stderr");
  app.add_flag("--no-repair", no_repair, "only triangulate, do not repair");
  return umbra::run_tool(app, argc, argv, [&] {
    umbra::mesh::ImportReport imported;
    umbra::mesh::TriangleMesh mesh = umbra::mesh::read_mesh(input, &imported);
    nlohmann::json report = {{"input", input}, {"import", imported.to_json()}};
    if (!no_repair) report["repair"] = umbra::mesh::repair_mesh(mesh).to_json();
    const auto [lo, hi] = mesh.bounds();
    report["bounds"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
    report["faces"] = mesh.num_faces();
    report["vertices"] = mesh.vertices.size();
    umbra::mesh::write_ply(output, mesh);
    umbra::write_report(report_path, report);
  });
}
