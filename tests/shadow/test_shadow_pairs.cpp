// The pairs file of umbra-sun --from-shadows: corners and shadow tips given in 3D, as a pixel on the mesh, or
// triangulated from pixels of two views, on a synthetic town under a known sun.
#include <catch2/catch.hpp>
#include <fstream>

#include "../register/town_scene.hpp"
#include "../test_data.hpp"
#include "sensor/view_sensor.hpp"
#include "shadow/shadow_pairs.hpp"

using namespace umbra;

namespace {

io::View view_at(const std::string& name, const Eigen::Vector3d& eye) {
  io::View v;
  v.name = name;
  v.camera = camera::Camera(camera::Model::Pinhole, 640, 480, {500, 500, 320, 240});
  v.cam_from_world = testing::look_at(eye, {0, 0, 1});
  return v;
}

nlohmann::json pixel(const io::View& v, const Eigen::Vector3d& x) {
  const auto p = sensor::make_sensor(v, std::nullopt)->project(x);
  REQUIRE(p);
  return {p->x(), p->y()};
}

std::string write(const std::string& name, const nlohmann::json& j) {
  const auto path = (scratch_dir("shadow_pairs") / name).string();
  std::ofstream(path) << j.dump();
  return path;
}

}  // namespace

TEST_CASE("shadow pairs in every form give the sun they were made with", "[shadow]") {
  const mesh::TriangleMesh town = testing::town();
  const raycast::Scene scene(town);
  const Eigen::Vector3d sun = Eigen::Vector3d(-0.4, 0.3, 0.85).normalized();
  const std::vector<io::View> views = {view_at("a", {-12, -14, 14}), view_at("b", {14, -10, 12})};
  // A box's top corner, a box's corner and a point on a wall facing view a, each with the point below it
  // along the sun's direction on the ground plane z = 0 (hidden or not: tips given as pixels of two views are
  // triangulated, which needs no surface).
  const Eigen::Vector3d c1(2.5, 2, 2), c2(-1, -2, 3), c3(-2, -2, 1.5);
  auto tip = [&](const Eigen::Vector3d& c) { return Eigen::Vector3d(c - c.z() / sun.z() * sun); };
  // c1's tip must be seen on the ground by view b for its tip_pixel to reach it through the mesh.
  const auto sensor_b = sensor::make_sensor(views[1], std::nullopt);
  const auto ray_b = sensor_b->ray(*sensor_b->project(tip(c1)));
  const auto hit_b = scene.intersect(ray_b->origin, ray_b->direction);
  REQUIRE(hit_b);
  REQUIRE((ray_b->origin + hit_b->distance * ray_b->direction - tip(c1)).norm() < 1e-4);
  auto both = [&](const Eigen::Vector3d& x) {
    return nlohmann::json{{{"view", "a"}, {"pixel", pixel(views[0], x)}}, {{"view", "b"}, {"pixel", pixel(views[1], x)}}};
  };
  const nlohmann::json file = {
      {"up", {0, 0, 1}},
      {"pairs",
       {{{"corner", {c1.x(), c1.y(), c1.z()}}, {"view", "b"}, {"tip_pixel", pixel(views[1], tip(c1))}},
        {{"corner_pixels", both(c2)}, {"tip_pixels", both(tip(c2))}},
        {{"view", "a"}, {"corner_pixel", pixel(views[0], c3)}, {"tip_pixels", both(tip(c3))}}}}};
  const auto pairs = shadow::read_shadow_pairs(write("pairs.json", file), views, scene, std::nullopt);
  REQUIRE(pairs.pairs.size() == 3);
  CHECK((pairs.pairs[0].tip - tip(c1)).norm() < 1e-4);
  CHECK((pairs.pairs[1].corner - c2).norm() < 1e-6);
  CHECK((pairs.pairs[2].corner - c3).norm() < 1e-4);
  CHECK(pairs.used[1]["triangulated"]["corner_pixels"]["views"] == 2);
  const auto report = shadow::sun_from_shadow_pairs(pairs, std::nullopt);
  const Eigen::Vector3d measured(report["toward_sun_frame"][0], report["toward_sun_frame"][1], report["toward_sun_frame"][2]);
  CHECK(std::acos(std::min(1.0, measured.dot(sun))) * 180 / M_PI < 0.01);
  CHECK(report["up_from"] == "pairs file");
}

TEST_CASE("a bad pairs file names the pair and the field", "[shadow]") {
  const mesh::TriangleMesh town = testing::town();
  const raycast::Scene scene(town);
  const std::vector<io::View> views = {view_at("a", {-12, -14, 14})};
  auto error_of = [&](const nlohmann::json& j) {
    try {
      shadow::read_shadow_pairs(write("bad.json", j), views, scene, std::nullopt);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of({{"pairs", {{{"corner", {0, 0, 1}}}}}}), Catch::Contains("pair 0") && Catch::Contains("tip_pixel"));
  CHECK_THAT(error_of({{"pairs", {{{"corner", {0, "x", 1}}, {"tip_pixel", {1, 2}}}}}}),
             Catch::Contains("pair 0") && Catch::Contains("corner") && Catch::Contains("expected numbers"));
  CHECK_THAT(error_of({{"pairs", {{{"corner", {0, 0, 1}}, {"view", "zz"}, {"tip_pixel", {1, 2}}}}}}),
             Catch::Contains("no view named 'zz'"));
  CHECK_THAT(error_of({{"pairs", 3}}), Catch::Contains("pairs: expected an array"));
}
