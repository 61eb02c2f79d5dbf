#include <catch2/catch.hpp>
#include <cmath>

#include "mesh/shapes.hpp"
#include "raycast/item_buffer.hpp"
#include "test_data.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

mesh::TriangleMesh quad(const std::array<Vector3d, 4>& c) {
  mesh::TriangleMesh m;
  m.vertices.assign(c.begin(), c.end());
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  m.object_ids = {0, 0};
  m.source_faces = {0, 0};
  return m;
}

mesh::TriangleMesh unit_cube() {
  mesh::TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // Outward counter-clockwise faces: -z, +z, -y, +y, -x, +x.
  m.faces = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
             {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  m.object_ids.assign(12, 0);
  m.source_faces = {0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5};
  return m;
}

Rigid3 pose_looking_down_z(const Vector3d& center) { return Rigid3{Eigen::Quaterniond::Identity(), -center}; }

}  // namespace

TEST_CASE("unit cube seen along its axis: analytic depth and the front face's ids", "[raycast]") {
  const auto cube = unit_cube();
  const raycast::Scene scene(cube);
  const camera::Camera cam(camera::Model::Pinhole, 64, 64, {200, 200, 32, 32});
  // Camera at (0.5, 0.5, -4) looking along +z: it sees the z = 0 face (ids 1 and 2) at z-depth exactly 4.
  const Rigid3 cam_from_world = pose_looking_down_z({0.5, 0.5, -4});
  raycast::ItemBufferOptions options;
  options.depth = raycast::DepthKind::Z;
  const auto buffer = raycast::render_item_buffer(scene, cam, cam_from_world, options);
  int seen = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const auto id = buffer.ids.at(x, y);
      const Eigen::Vector2d m((x + 0.5 - 32) / 200, (y + 0.5 - 32) / 200);  // ideal coordinates of the pixel centre
      const bool inside = std::abs(m.x() * 4) < 0.5 && std::abs(m.y() * 4) < 0.5;
      if (std::abs(std::abs(m.x() * 4) - 0.5) < 0.02 || std::abs(std::abs(m.y() * 4) - 0.5) < 0.02) continue;
      CHECK((id != 0) == inside);
      if (!inside) continue;
      ++seen;
      CHECK((id == 1 || id == 2));
      CHECK(buffer.depth.at(x, y) == Approx(4.0).epsilon(1e-4));
    }
  CHECK(seen > 100);
  options.depth = raycast::DepthKind::Range;
  const auto ranged = raycast::render_item_buffer(scene, cam, cam_from_world, options);
  const Eigen::Vector3d dir = cam.ray({10.5, 20.5})->normalized();
  CHECK(ranged.depth.at(10, 20) == Approx(4.0 / dir.z()).epsilon(1e-4));
}

TEST_CASE("tilted plane: every pixel's depth is analytic, pixel centres at +0.5", "[raycast]") {
  // Plane through (0, 0, 5) with normal n; a big quad of it.
  const Vector3d n = Vector3d(0.3, -0.2, -1).normalized();
  const Vector3d p0(0, 0, 5);
  const Vector3d u = n.cross(Vector3d::UnitX()).normalized(), v = n.cross(u);
  const auto plane = quad({p0 - 20 * u - 20 * v, p0 + 20 * u - 20 * v, p0 + 20 * u + 20 * v, p0 - 20 * u + 20 * v});
  const raycast::Scene scene(plane);
  const camera::Camera cam(camera::Model::OpenCV, 120, 90, {100, 101, 60, 45, -0.1, 0.01, 0.001, -0.001});
  const auto buffer = raycast::render_item_buffer(scene, cam, Rigid3{}, {});
  double worst = 0;
  for (int y = 0; y < 90; ++y)
    for (int x = 0; x < 120; ++x) {
      const Vector3d d = *cam.ray(camera::pixel_center(x, y));
      const double t = n.dot(p0) / n.dot(d);  // ray from the origin
      REQUIRE(buffer.ids.at(x, y) != 0);
      worst = std::max(worst, std::abs(buffer.depth.at(x, y) - t) / t);
    }
  CHECK(worst < 1e-4);

  // A half plane x >= 0 at z = 5 seen by a pinhole with cx = 60: column 60 (centre 60.5) sees it, column 59 not.
  const auto half = quad({Vector3d(0, -10, 5), {10, -10, 5}, {10, 10, 5}, {0, 10, 5}});
  const raycast::Scene half_scene(half);
  const camera::Camera pinhole(camera::Model::Pinhole, 120, 90, {100, 100, 60, 45});
  const auto edge = raycast::render_item_buffer(half_scene, pinhole, Rigid3{}, {});
  for (int y = 0; y < 90; ++y) {
    CHECK(edge.ids.at(59, y) == 0);
    CHECK(edge.ids.at(60, y) != 0);
  }
}

TEST_CASE("a scene 6,000 km from its origin gives the same item buffer", "[raycast]") {
  const auto cube = unit_cube();
  const camera::Camera cam(camera::Model::SimpleRadial, 160, 120, {150, 80, 60, -0.05});
  const Eigen::Quaterniond q = Eigen::AngleAxisd(0.3, Vector3d(1, 2, 0.5).normalized()) * Eigen::Quaterniond::Identity();
  const Vector3d center(0.2, -0.4, -3.2);
  const Rigid3 cam_from_world{q, -(q * center)};
  const auto near = raycast::render_item_buffer(raycast::Scene(cube), cam, cam_from_world, {});

  const Vector3d offset(3.5e6, 3.5e6, 3.5e6);  // |offset| = 6,062 km, an ECEF magnitude
  auto far_cube = cube;
  for (auto& p : far_cube.vertices) p += offset;
  const Rigid3 far_pose{q, -(q * (center + offset))};
  const auto far = raycast::render_item_buffer(raycast::Scene(far_cube), cam, far_pose, {});
  std::size_t differing = 0, visible = 0;
  double worst_depth = 0;
  for (std::size_t i = 0; i < near.ids.pixels.size(); ++i) {
    differing += near.ids.pixels[i] != far.ids.pixels[i];
    if (near.ids.pixels[i] && near.ids.pixels[i] == far.ids.pixels[i]) {
      ++visible;
      worst_depth = std::max(worst_depth, double(std::abs(near.depth.pixels[i] - far.depth.pixels[i])));
    }
  }
  CHECK(visible > 1000);
  CHECK(differing == 0);
  CHECK(worst_depth < 1e-5);
}

TEST_CASE("supersampling keeps the majority face and counts its rays", "[raycast]") {
  const auto cube = unit_cube();
  const raycast::Scene scene(cube);
  const camera::Camera cam(camera::Model::Pinhole, 32, 32, {100, 100, 16, 16});
  raycast::ItemBufferOptions options;
  options.supersampling = 4;
  const auto buffer = raycast::render_item_buffer(scene, cam, pose_looking_down_z({0.5, 0.5, -4}), options);
  CHECK(buffer.rays == 32 * 32 * 16);
  CHECK((buffer.ids.at(16, 16) == 1 || buffer.ids.at(16, 16) == 2));
  CHECK(buffer.ids.at(0, 0) == 0);
  options.packets = false;
  const auto single = raycast::render_item_buffer(scene, cam, pose_looking_down_z({0.5, 0.5, -4}), options);
  // Samples exactly on the diagonal shared by a face's two triangles may go either way: compare cube faces.
  auto cube_face = [&](std::uint32_t id) { return id == 0 ? -1 : int(cube.source_faces[id - 1]); };
  for (std::size_t i = 0; i < buffer.ids.pixels.size(); ++i) CHECK(cube_face(single.ids.pixels[i]) == cube_face(buffer.ids.pixels[i]));
}

TEST_CASE("adaptive supersampling refines only where faces meet, and agrees with full supersampling", "[raycast]") {
  const auto cube = unit_cube();
  const raycast::Scene scene(cube);
  const camera::Camera cam(camera::Model::OpenCV, 160, 120, {150, 150, 80, 60, -0.1, 0.02, 0, 0});
  // An oblique view: three faces and a silhouette.
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.5, Vector3d::UnitX()) * Eigen::AngleAxisd(-0.6, Vector3d::UnitY())).toRotationMatrix();
  const Rigid3 pose{Eigen::Quaterniond(r), Vector3d(-0.4, -0.3, 3.5)};
  raycast::ItemBufferOptions options;
  options.supersampling = 8;
  const auto full = raycast::render_item_buffer(scene, cam, pose, options);
  options.adaptive = true;
  const auto adaptive = raycast::render_item_buffer(scene, cam, pose, options);
  std::size_t object = 0, differ = 0;
  auto cube_face = [&](std::uint32_t id) { return id == 0 ? -1 : int(cube.source_faces[id - 1]); };
  for (std::size_t i = 0; i < full.ids.pixels.size(); ++i) {
    object += full.ids.pixels[i] != 0;
    differ += cube_face(full.ids.pixels[i]) != cube_face(adaptive.ids.pixels[i]);
  }
  INFO("adaptive: " << adaptive.rays << " rays (" << adaptive.pixels_refined << " pixels refined) against " << full.rays
                    << "; " << differ << " of " << object << " pixels differ");
  CHECK(object > 1500);
  CHECK(adaptive.pixels_refined > 100);
  CHECK(adaptive.rays < full.rays / 5);
  CHECK(differ <= object / 500);
}

TEST_CASE("occlusion queries, single and 16 at a time, agree with closest-hit queries", "[raycast]") {
  const auto cube = unit_cube();
  const raycast::Scene scene(cube);
  // Rays from a grid of points around the cube toward a fixed direction: some pass it, some meet it, some start
  // inside it; t_near and t_far cut some of the hits off.
  const Vector3d direction = Vector3d(0.3, -0.5, 0.8).normalized();
  std::array<Vector3d, 16> origins, directions;
  std::array<bool, 16> valid{}, blocked{};
  int lane = 0, met = 0, checked = 0;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 4; ++k) {
        const Vector3d o(-1 + 0.25 * i, -1 + 0.25 * j, -1.5 + 0.9 * k);
        const double t_near = (i + j) % 3 == 0 ? 0.4 : 0.0, t_far = (i + k) % 5 == 0 ? 1.0 : INFINITY;
        const bool expected = bool(scene.intersect(o, direction, t_near, t_far));
        CHECK(scene.occluded(o, direction, t_near, t_far) == expected);
        met += expected;
        if (t_near == 0 && std::isinf(t_far)) {
          origins[lane] = o, directions[lane] = direction, valid[lane] = (i + j + k) % 7 != 0;
          if (++lane == 16) {
            scene.occluded16(origins, directions, valid, 0.0, blocked);
            for (int l = 0; l < 16; ++l) {
              CHECK(blocked[l] == (valid[l] && bool(scene.intersect(origins[l], directions[l]))));
              ++checked;
            }
            lane = 0;
          }
        }
      }
  CHECK(met > 50);
  CHECK(checked > 200);
}

TEST_CASE("tiled packets give the item buffer of single rays", "[raycast]") {
  const auto cube = unit_cube();
  const raycast::Scene scene(cube);
  const camera::Camera cam(camera::Model::OpenCV, 203, 149, {180, 185, 101, 74, -0.1, 0.02, 0.001, -0.002});
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Vector3d(1, -1, 0.3).normalized()));
  const Rigid3 pose{q, -(q * Vector3d(0.1, -0.6, -2.8))};
  raycast::ItemBufferOptions single;
  single.packets = false;
  const auto a = raycast::render_item_buffer(scene, cam, pose, single);
  const auto b = raycast::render_item_buffer(scene, cam, pose, {});
  std::size_t differing = 0, visible = 0;
  for (std::size_t i = 0; i < a.ids.pixels.size(); ++i) {
    differing += a.ids.pixels[i] != b.ids.pixels[i];
    visible += a.ids.pixels[i] != 0;
    if (a.ids.pixels[i] == b.ids.pixels[i] && a.ids.pixels[i]) CHECK(a.depth.pixels[i] == b.depth.pixels[i]);
  }
  CHECK(visible > 2000);
  CHECK(differing <= 3);  // a ray through an edge two faces share may go to either
  CHECK(a.rays == b.rays);
}

TEST_CASE("an item buffer cast only where a mask says: those pixels as a full render has them, the rest empty", "[raycast]") {
  const auto cube = unit_cube();
  const raycast::Scene scene(cube);
  const camera::Camera cam(camera::Model::SimplePinhole, 203, 149, {180, 101, 74});
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Vector3d(1, -1, 0.3).normalized()));
  const Rigid3 pose{q, -(q * Vector3d(0.1, -0.6, -2.8))};
  const auto full = raycast::render_item_buffer(scene, cam, pose, {});
  Image<std::uint8_t> band(203, 149, 1, 0);
  for (int y = 0; y < 149; ++y)
    for (int x = 0; x < 203; ++x) band.at(x, y) = (x + 2 * y) % 11 < 4;  // crosses every 4 x 4 tile unevenly
  raycast::ItemBufferOptions options;
  options.cast_only = &band;
  const auto part = raycast::render_item_buffer(scene, cam, pose, options);
  std::size_t marked = 0, differ = 0, outside = 0, visible = 0;
  for (std::size_t i = 0; i < band.pixels.size(); ++i) {
    if (!band.pixels[i]) {
      outside += part.ids.pixels[i] != 0 || part.depth.pixels[i] == part.depth.pixels[i];
      continue;
    }
    ++marked;
    visible += full.ids.pixels[i] != 0;
    differ += part.ids.pixels[i] != full.ids.pixels[i] ||
              (full.ids.pixels[i] && part.depth.pixels[i] != full.depth.pixels[i]);
  }
  CHECK(visible > 500);
  CHECK(differ == 0);
  CHECK(outside == 0);
  CHECK(part.rays == marked);
  options.supersampling = 3;
  CHECK_THROWS_WITH(raycast::render_item_buffer(scene, cam, pose, options), Catch::Contains("one ray a pixel"));
}


TEST_CASE("packets whose directions have tiny components of both signs hit what single rays hit", "[raycast]") {
  // Rays like a nadir pushbroom's: across-track components of both signs, along-track ones of +-1e-19 (rounding
  // in its rotations) or zero. Embree's coherent packets lost every hit of such packets in the README's pushbroom
  // (16 black columns beside nadir; reproduced in test_pushbroom_render.cpp); here packets and single rays must
  // agree for each sign pattern.
  const auto square = mesh::ground_grid(20, 40);
  const raycast::Scene scene(square);
  for (const double along : {1e-19, -1e-19, 1e-25, 0.0, -0.0, 3e-18})
  for (const int side : {-1, 0, 1}) {  // the packet left of nadir, right of it, or across it
    std::array<Vector3d, 16> origins, directions;
    std::array<bool, 16> valid;
    for (int l = 0; l < 16; ++l) {
      const double across = side == 0 ? (l - 7.5) * 1e-3 : side * (l + 1) * 1e-3;
      origins[l] = Vector3d(-2, -17.98, 40);
      directions[l] = Vector3d(across, across > 0 ? -along : along, -1).normalized();
      valid[l] = true;
    }
    std::array<std::optional<raycast::Hit>, 16> hits;
    scene.intersect16(origins, directions, valid, hits);
    std::array<std::uint32_t, 16> faces;
    std::array<float, 16> distances;
    scene.intersect16(origins, directions, valid, faces, distances);
    bool blocked_all = true;
    std::array<bool, 16> blocked;
    scene.occluded16(origins, directions, valid, 0.0, blocked);
    for (int l = 0; l < 16; ++l) {
      const auto single = scene.intersect(origins[l], directions[l]);
      INFO("along " << along << ", side " << side << ", lane " << l);
      REQUIRE(single);
      REQUIRE(hits[l]);
      CHECK(hits[l]->face == single->face);
      CHECK(faces[l] == single->face);
      CHECK(hits[l]->distance == Approx(single->distance).epsilon(1e-9));
      blocked_all = blocked_all && blocked[l];
    }
    CHECK(blocked_all);
  }
}

TEST_CASE("a stray triangle far away leaves the item buffer of the scene as it was; one beyond the bound is refused",
          "[raycast]") {
  const auto square = mesh::ground_grid(20, 8);
  const camera::Camera cam(camera::Model::Pinhole, 200, 200, {300, 300, 100, 100});
  const Rigid3 pose{Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Vector3d::UnitX())), {0, 0, 60}};  // 60 m up, nadir
  const auto alone = raycast::render_item_buffer(raycast::Scene(square), cam, pose, {});
  auto with_stray = square;
  const auto first = std::uint32_t(with_stray.vertices.size());
  for (const Vector3d& v : {Vector3d(1e8, 0, 0), Vector3d(1e8 - 1, 1, 0), Vector3d(1e8 - 1, 0, 1)}) with_stray.vertices.push_back(v);
  with_stray.faces.push_back({first, first + 1, first + 2});
  with_stray.object_ids.push_back(0);
  with_stray.source_faces.push_back(0);
  const auto stray = raycast::render_item_buffer(raycast::Scene(with_stray), cam, pose, {});
  std::size_t differing = 0, visible = 0;
  double worst_depth = 0;
  for (std::size_t i = 0; i < alone.ids.pixels.size(); ++i) {
    differing += alone.ids.pixels[i] != stray.ids.pixels[i];
    if (alone.ids.pixels[i] == 0) continue;
    ++visible;
    worst_depth = std::max(worst_depth, double(std::abs(alone.depth.pixels[i] - stray.depth.pixels[i])));
  }
  CHECK(visible > 10000);
  CHECK(differing == 0);
  CHECK(worst_depth < 1e-4);
  with_stray.vertices[first] = Vector3d(1e12, 0, 0);
  CHECK_THROWS_WITH(raycast::Scene(with_stray), Catch::Contains("vertex " + std::to_string(first)) &&
                                                    Catch::Contains("from the origin; expected at most"));
}

TEST_CASE("hit distances from an orbit are exact in double, not float-precise", "[raycast]") {
  // 694 km above a 40 m square: Embree's float range is good to 0.04-0.1 m there; the plane of the face it
  // returns, met in double, gives the range to the micrometre.
  const auto square = mesh::ground_grid(20, 8);
  const raycast::Scene scene(square);
  double worst = 0;
  for (int i = 0; i < 50; ++i) {
    const Vector3d origin(137.25 * i - 3000, 4000 - 91.5 * i, 694e3);
    const Vector3d target(-19 + 0.77 * i, 19 - 0.71 * i, 0);
    const Vector3d direction = (target - origin).normalized();
    const auto hit = scene.intersect(origin, direction);
    REQUIRE(hit);
    worst = std::max(worst, std::abs(hit->distance - (target - origin).norm()));
  }
  CHECK(worst < 1e-6);
}
