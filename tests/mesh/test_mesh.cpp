#include <catch2/catch.hpp>
#include <fstream>

#include "core/error.hpp"
#include "mesh/mesh.hpp"
#include "mesh/mesh_support.hpp"
#include "test_data.hpp"

using namespace umbra;

TEST_CASE("OBJ with groups, polygons and defects: triangulated, repaired, ids kept", "[mesh]") {
  const auto dir = scratch_dir("mesh_obj");
  std::ofstream(dir / "in.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 9 9 9\n"
                                   "g ground\nf 1 2 3 4\n"     // quad -> 2 triangles
                                   "g wall\nf 1 2 5\n"         // collinear: zero area
                                   "f 2 3 6\n"                 // a real triangle
                                   "f 6 3 2\n";                // the same triangle, other winding
  mesh::ImportReport imported;
  auto m = mesh::read_mesh((dir / "in.obj").string(), &imported);
  CHECK(imported.polygons_triangulated == 1);
  CHECK(imported.triangles == 5);
  CHECK(imported.object_source == "obj:groups");
  const auto report = mesh::repair_mesh(m);
  CHECK(report.degenerate_faces_removed == 1);
  CHECK(report.duplicate_faces_removed == 1);
  CHECK(report.unreferenced_vertices_removed == 2);  // vertex 7 and vertex 5 (only used by the degenerate face)
  REQUIRE(m.num_faces() == 3);
  CHECK(m.object_names[m.object_ids[0]] == "ground");
  CHECK(m.object_names[m.object_ids[1]] == "ground");
  CHECK(m.object_names[m.object_ids[2]] == "wall");
  CHECK(m.source_faces == std::vector<std::uint32_t>{0, 0, 2});
  CHECK(m.vertices.size() == 5);
  CHECK(m.face_area(0) + m.face_area(1) == Approx(1.0));

  mesh::write_ply((dir / "out.ply").string(), m);
  mesh::ImportReport again;
  const auto back = mesh::read_mesh((dir / "out.ply").string(), &again);
  CHECK(back.num_faces() == 3);
  CHECK(again.object_source == "ply:object_id");
  CHECK(back.object_ids == m.object_ids);
  for (std::size_t f = 0; f < 3; ++f)
    for (int k = 0; k < 3; ++k) CHECK((back.vertices[back.faces[f][k]] - m.vertices[m.faces[f][k]]).norm() < 1e-6);
}

TEST_CASE("OFF and ascii PLY are read", "[mesh]") {
  const auto dir = scratch_dir("mesh_formats");
  std::ofstream(dir / "t.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  CHECK(mesh::read_mesh((dir / "t.off").string()).num_faces() == 2);
  std::ofstream(dir / "t.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                  "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  CHECK(mesh::read_mesh((dir / "t.ply").string()).num_faces() == 1);
}

TEST_CASE("bad mesh input", "[mesh]") {
  const auto dir = scratch_dir("mesh_bad");
  CHECK_THROWS_WITH(mesh::read_mesh((dir / "missing.ply").string()), Catch::Contains("missing.ply") && Catch::Contains("not found"));
  std::ofstream(dir / "x.dae") << "nothing";
  CHECK_THROWS_WITH(mesh::read_mesh((dir / "x.dae").string()), Catch::Contains("unsupported mesh format"));
  std::ofstream(dir / "garbage.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nend_header\n";
  CHECK_THROWS_AS(mesh::read_mesh((dir / "garbage.ply").string()), Error);
}

TEST_CASE("Sceaux meshes import with every face", "[mesh][real]") {
  REQUIRE_DATA("sceaux/mesh/scene_mesh.ply");
  mesh::ImportReport imported;
  auto m = mesh::read_mesh(data_path("sceaux/mesh/scene_mesh.ply"), &imported);
  CHECK(imported.file_faces == 14709);
  CHECK(m.num_faces() == 14709);
  CHECK(m.vertices.size() == 7378);
  const auto report = mesh::repair_mesh(m);
  CHECK(report.output_faces + report.degenerate_faces_removed + report.duplicate_faces_removed == 14709);
}

TEST_CASE("PLY export keeps double precision at UTM and ECEF magnitudes", "[mesh]") {
  const auto dir = scratch_dir("mesh_precision");
  mesh::TriangleMesh m;
  // A 1 mm triangle at ECEF magnitude: float would round every coordinate to about 0.5 m.
  const Eigen::Vector3d base(4'789'123.4567, 176'543.2109, 4'195'876.5432);
  m.vertices = {base, base + Eigen::Vector3d(0.001, 0, 0), base + Eigen::Vector3d(0, 0.001, 0.0003)};
  m.faces = {{0, 1, 2}};
  m.object_ids = {7};
  m.source_faces = {3};
  mesh::write_ply((dir / "far.ply").string(), m);
  mesh::ImportReport report;
  const auto back = mesh::read_mesh((dir / "far.ply").string(), &report);
  REQUIRE(back.num_faces() == 1);
  for (int k = 0; k < 3; ++k) CHECK((back.vertices[back.faces[0][k]] - m.vertices[m.faces[0][k]]).norm() == 0);
  CHECK(back.object_ids.size() == 1);
  CHECK(back.face_area(0) == Approx(m.face_area(0)).epsilon(1e-6));
}

TEST_CASE("faces far from every reconstructed point are removed, with their unused vertices", "[mesh]") {
  // A 10 x 10 grid of unit cells (200 triangles) at z = 0; points on a 0.25 grid over the left half only.
  umbra::mesh::TriangleMesh m;
  for (int j = 0; j <= 10; ++j)
    for (int i = 0; i <= 10; ++i) m.vertices.emplace_back(i, j, 0);
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) {
      const std::uint32_t a = j * 11 + i;
      m.faces.push_back({a, a + 1, a + 12});
      m.faces.push_back({a, a + 12, a + 11});
    }
  m.object_ids.assign(m.faces.size(), 7);
  m.source_faces.resize(m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) m.source_faces[f] = std::uint32_t(f);
  std::vector<Eigen::Vector3d> points;
  for (double y = 0.125; y < 10; y += 0.25)
    for (double x = 0.125; x < 5; x += 0.25) points.emplace_back(x, y, 0.01);
  CHECK(umbra::mesh::median_spacing(points) == Approx(0.25).epsilon(1e-6));
  const auto report = umbra::mesh::keep_supported_faces(m, points, 4);  // 1 unit
  CHECK(report.distance == Approx(1.0).epsilon(1e-6));
  // Cells with centres up to x = 5 + 1 are kept: columns 0..5 (the face centres of column 5 lie at x 5.33, 5.67).
  CHECK(report.faces_removed == 80);
  CHECK(m.num_faces() == 120);
  CHECK(m.vertices.size() == 7 * 11);
  for (std::size_t f = 0; f < m.num_faces(); ++f) {
    CHECK(m.object_ids[f] == 7);
    for (auto v : m.faces[f]) CHECK(m.vertices[v].x() <= 6);
  }
  m.validate("after support");
  std::vector<Eigen::Vector3d> one{{0, 0, 0}};
  CHECK_THROWS(umbra::mesh::keep_supported_faces(m, one, 4));
}
