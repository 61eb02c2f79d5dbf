#include <catch2/catch.hpp>

#include "raycast/item_buffer.hpp"
#include "register/edges.hpp"
#include "town_scene.hpp"

using namespace umbra;
using Eigen::Vector3d;

TEST_CASE("creases split by whether a face turned down meets them (ledge undersides)", "[register]") {
  // A wall (y = 0, facing -y) with a ledge: its underside (facing down) at z = 1, its front (facing -y) at
  // y = -0.2 from z = 1 to 1.1, its top (facing up) at z = 1.1. Seen from in front and below.
  mesh::TriangleMesh m;
  auto quad = [&](Vector3d a, Vector3d b, Vector3d c, Vector3d d) {
    const auto base = std::uint32_t(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, c, d});
    m.faces.push_back({base, base + 1, base + 2});
    m.faces.push_back({base, base + 2, base + 3});
  };
  quad({-1, 0, 0}, {1, 0, 0}, {1, 0, 1}, {-1, 0, 1});            // wall below, normal -y
  quad({-1, 0, 1}, {1, 0, 1}, {1, -0.2, 1}, {-1, -0.2, 1});      // underside, normal -z
  quad({-1, -0.2, 1}, {-1, -0.2, 1.1}, {1, -0.2, 1.1}, {1, -0.2, 1});  // front, normal -y
  quad({-1, -0.2, 1.1}, {1, -0.2, 1.1}, {1, 0, 1.1}, {-1, 0, 1.1});    // top, normal +z
  quad({-1, 0, 1.1}, {-1, 0, 2}, {1, 0, 2}, {1, 0, 1.1});          // wall above
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
  REQUIRE(m.face_normal(2).z() < -0.99);  // the underside faces down (outward winding)
  REQUIRE(m.face_normal(6).z() > 0.99);
  const raycast::Scene scene(m);
  // Cameras 4 m in front looking along +y (image rows down = -z), one below the ledge, one above it.
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const camera::Camera cam(camera::Model::Pinhole, 200, 200, {400, 400, 100, 100});
  registration::BoundaryOptions o;
  o.silhouettes = o.object_changes = false;
  o.depth_jump = 0.5;  // the ledge's few centimetres are no occlusion step here
  o.up = Vector3d::UnitZ();
  struct Seen {
    Image<float> under, other;
    double eye_z;
  };
  auto look_from = [&](double eye_z) {
    const Vector3d eye(0, -4, eye_z);
    const auto buffer = raycast::render_item_buffer(scene, cam, Rigid3{Eigen::Quaterniond(r), -(r * eye)});
    Seen seen{{}, {}, eye_z};
    o.crease_side = registration::BoundaryOptions::CreaseSide::NextToUnderside;
    seen.under = registration::model_boundaries(registration::model_edge_strength(buffer.ids, buffer.depth, m, o));
    o.crease_side = registration::BoundaryOptions::CreaseSide::AwayFromUnderside;
    seen.other = registration::model_boundaries(registration::model_edge_strength(buffer.ids, buffer.depth, m, o));
    return seen;
  };
  auto marked = [](const Seen& seen, const Image<float>& b, double y, double z) {
    const int row = int(100 - 400 * (z - seen.eye_z) / (y + 4));
    for (int dy = -1; dy <= 1; ++dy)
      if (b.at(100, row + dy) > 0) return true;
    return false;
  };
  // From below: the underside's two creases (wall below / underside, underside / front) are "under" ones.
  const Seen below = look_from(0.4);
  CHECK(marked(below, below.under, 0, 1));
  CHECK(marked(below, below.under, -0.2, 1));
  CHECK_FALSE(marked(below, below.other, 0, 1));
  CHECK_FALSE(marked(below, below.other, -0.2, 1));
  // From above: the top's two creases (front / top, top / wall above) are the others.
  const Seen above = look_from(1.6);
  CHECK(marked(above, above.other, -0.2, 1.1));
  CHECK(marked(above, above.other, 0, 1.1));
  CHECK_FALSE(marked(above, above.under, -0.2, 1.1));
  CHECK_FALSE(marked(above, above.under, 0, 1.1));
}

TEST_CASE("outlines where the mesh itself ends are told apart from the scene's silhouettes", "[register]") {
  // An open plate (x in [-2, -0.5], a reconstruction that stops there) beside a closed box (x in [0.5, 2]),
  // both facing a camera on -y, against nothing.
  mesh::TriangleMesh m;
  m.vertices = {{-2, 0, 0}, {-0.5, 0, 0}, {-0.5, 0, 1.5}, {-2, 0, 1.5}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  mesh::add_box(m, {0.5, 0, 0}, {2, 1.5, 1.5});
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
  const auto border = mesh::faces_at_open_border(m);
  REQUIRE(border.size() == 14);
  CHECK(border[0]);
  CHECK(border[1]);
  for (std::size_t i = 2; i < 14; ++i) CHECK_FALSE(border[i]);  // the box is closed

  const raycast::Scene scene(m);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const Vector3d eye(0, -6, 0.75);
  const camera::Camera cam(camera::Model::Pinhole, 200, 200, {50, 50, 100, 100});
  const auto buffer = raycast::render_item_buffer(scene, cam, Rigid3{Eigen::Quaterniond(r), -(r * eye)});
  auto column_of = [&](double x) { return int(100 + 50 * x / 6); };
  auto marked_near = [&](const Image<float>& b, int column) {
    for (int dx = -1; dx <= 1; ++dx)
      if (b.at(column + dx, 100) > 0) return true;
    return false;
  };
  registration::BoundaryOptions o;
  o.border_faces = &border;
  const auto scene_edges = registration::model_boundaries(registration::model_edge_strength(buffer.ids, buffer.depth, m, o));
  CHECK_FALSE(marked_near(scene_edges, column_of(-2)));  // where the plate stops
  CHECK_FALSE(marked_near(scene_edges, column_of(-0.5)));
  CHECK(marked_near(scene_edges, column_of(0.5)));  // the box's silhouette
  CHECK(marked_near(scene_edges, column_of(2)));
  o.mesh_ends = true;
  const auto all_edges = registration::model_boundaries(registration::model_edge_strength(buffer.ids, buffer.depth, m, o));
  CHECK(marked_near(all_edges, column_of(-2)));
  CHECK(marked_near(all_edges, column_of(-0.5)));
  CHECK(marked_near(all_edges, column_of(0.5)));
}
