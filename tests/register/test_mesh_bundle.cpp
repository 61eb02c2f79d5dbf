#include <catch2/catch.hpp>
#include <random>

#include "io/reprojection.hpp"
#include "register/mesh_bundle.hpp"
#include "test_data.hpp"
#include "town_scene.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

const std::vector<double> kTrueLens{520, 520, 322, 236, -0.12, 0.03, 0.001, -0.0005};  // OPENCV

camera::Camera opencv(const std::vector<double>& params) { return camera::Camera(camera::Model::OpenCV, 640, 480, params); }

std::vector<Rigid3> ring_of_cameras() {
  std::vector<Rigid3> poses;
  for (int c = 0; c < 8; ++c) {
    const double a = -0.3 + 0.9 * c / 7;  // a half ring in front of the town, as photos of a facade are
    poses.push_back(umbra::testing::look_at({11 * std::cos(a), -11 * std::sin(a) - 2, 2.5 + (c % 3) * 2.5}, {0, 1, 1}));
  }
  return poses;
}

// Surface points where the true cameras' rays meet the town.
std::vector<Vector3d> town_points(const raycast::Scene& scene, const std::vector<Rigid3>& poses) {
  const camera::Camera truth = opencv(kTrueLens);
  std::vector<Vector3d> out;
  for (const auto& pose : poses) {
    const Rigid3 world_from_cam = pose.inverse();
    for (int u = 10; u < 640; u += 24)
      for (int v = 10; v < 480; v += 24) {
        const auto ray = truth.ray({u + 0.5, v + 0.5});
        if (!ray) continue;
        const Vector3d d = world_from_cam.rotation * *ray;
        const auto hit = scene.intersect(world_from_cam.translation, d);
        if (hit) out.push_back(world_from_cam.translation + hit->distance * d);
      }
  }
  return out;
}

// The photos' model as another pipeline would give it: keypoints of the true cameras, but the intrinsics of
// another calibration (non-square pixels, principal point at the image centre) and points off the surface.
io::ColmapModel miscalibrated_model(const raycast::Scene& scene, double noise_px) {
  const auto poses = ring_of_cameras();
  io::ColmapModel model = umbra::testing::observed_model(scene, opencv(kTrueLens), poses, town_points(scene, poses),
                                                         noise_px, 11);
  auto wrong = kTrueLens;
  wrong[1] *= 1.009;  // fy
  wrong[2] = 320;
  wrong[3] = 240;
  wrong[4] = -0.11;
  model.cameras.at(1).camera = opencv(wrong);
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0, 0.01);
  for (auto& [id, p] : model.points3d) p.xyz += Vector3d(gauss(rng), gauss(rng), gauss(rng));
  return model;
}

}  // namespace

TEST_CASE("mesh bundle adjustment recovers the calibration under which the mesh projects onto the keypoints",
          "[register][slow]") {
  const auto mesh = umbra::testing::town();
  const raycast::Scene scene(mesh);
  for (const double noise : {0.0, 0.3}) {
    auto model = miscalibrated_model(scene, noise);
    REQUIRE(model.points3d.size() > 1000);
    const auto report = registration::adjust_to_mesh(scene, model);
    const auto& found = model.cameras.at(1).camera.params();
    CAPTURE(noise, report.rounds.size(), found[0], found[1], found[2], found[3], found[4], found[5]);
    CHECK(report.converged);
    CHECK(report.refined.size() == 8);
    REQUIRE(report.intrinsics_sigma.size() == 1);
    const auto& sigma = report.intrinsics_sigma[0].second;
    for (std::size_t i = 0; i < 6; ++i) {
      CAPTURE(i, sigma[i]);
      if (noise == 0) {
        CHECK(std::abs(found[i] - kTrueLens[i]) < (i < 4 ? 0.05 : 1e-4));
      } else {
        // Within 4 stated standard errors, and those small: the fit knows how well it knows the camera.
        CHECK(std::abs(found[i] - kTrueLens[i]) < 4 * sigma[i]);
        CHECK(sigma[i] < (i < 4 ? 1.0 : 3e-3));
        CHECK(sigma[i] > 0);
      }
    }
    CHECK(report.reprojection_before_px > 2);
    // What is left is the keypoints' own noise: the mean of |2D Gaussian| is 1.25 sigma.
    CHECK(report.reprojection_after_px < (noise == 0 ? 0.01 : 1.25 * noise * 1.1));
    CHECK(report.surface_median_after < (noise == 0 ? 1e-4 : 0.01));
    CHECK(report.surface_median_after < report.surface_median_before);
    CHECK(report.images.size() == 8);
    // The stored errors are the new ones, as COLMAP's ERROR would be.
    const auto check = io::reproject_model(model);
    CHECK(check.max_difference_px < 1e-9);
  }
}

TEST_CASE("mesh bundle adjustment refines only the intrinsics it is given", "[register][slow]") {
  const auto mesh = umbra::testing::town();
  const raycast::Scene scene(mesh);
  auto model = miscalibrated_model(scene, 0);
  const auto start = model.cameras.at(1).camera.params();
  registration::MeshBundleOptions options;
  SECTION("none: poses and points move, the camera does not") {
    options.intrinsics.clear();
    const auto report = registration::adjust_to_mesh(scene, model, options);
    CHECK(model.cameras.at(1).camera.params() == start);
    CHECK(report.refined.empty());
    CHECK(report.reprojection_after_px < report.reprojection_before_px);
  }
  SECTION("a subset by name") {
    options.intrinsics = {"fy", "cx", "cy", "k1"};  // the others are right from the start
    const auto report = registration::adjust_to_mesh(scene, model, options);
    const auto& found = model.cameras.at(1).camera.params();
    CHECK(report.refined == std::vector<std::string>{"fy", "cx", "cy", "k1"});
    for (std::size_t i : {0u, 5u, 6u, 7u}) CHECK(found[i] == start[i]);
    for (std::size_t i : {1u, 2u, 3u}) CHECK(std::abs(found[i] - kTrueLens[i]) < 0.05);
  }
  SECTION("a name the model does not have") {
    options.intrinsics = {"fx", "k3"};
    CHECK_THROWS_WITH(registration::adjust_to_mesh(scene, model, options),
                      Catch::Contains("no parameter 'k3'") && Catch::Contains("fx, fy, cx, cy, k1, k2, p1, p2"));
  }
  SECTION("an iteration bound too small to converge is reported, not hidden") {
    options.max_rounds = 1;
    const auto report = registration::adjust_to_mesh(scene, model, options);
    CHECK_FALSE(report.converged);
    CHECK(report.rounds.size() == 1);
  }
}

TEST_CASE("mesh bundle adjustment refuses what the mesh cannot determine", "[register][slow]") {
  const auto town_mesh = umbra::testing::town();
  const raycast::Scene town_scene(town_mesh);
  SECTION("a single plane leaves a slide along it free") {
    const auto flat = umbra::testing::ground_only();
    const raycast::Scene scene(flat);
    std::vector<Vector3d> points;
    for (int i = -12; i <= 12; ++i)
      for (int j = -12; j <= 12; ++j) points.push_back({0.4 * i, 0.4 * j, 0});
    auto model = umbra::testing::observed_model(scene, opencv(kTrueLens), ring_of_cameras(), points);
    REQUIRE(model.points3d.size() > 100);
    CHECK_THROWS_WITH(registration::adjust_to_mesh(scene, model), Catch::Contains("free"));
  }
  SECTION("a model in another frame meets no surface") {
    auto model = miscalibrated_model(town_scene, 0);
    for (auto& [id, p] : model.points3d) p.xyz += Vector3d(1000, 0, 0);
    for (auto& [id, image] : model.images)
      image.cam_from_world.translation -= image.cam_from_world.rotation * Vector3d(1000, 0, 0);
    CHECK_THROWS_WITH(registration::adjust_to_mesh(town_scene, model), Catch::Contains("points meet the mesh"));
  }
}

TEST_CASE("Sceaux: the mesh bundle brings COLMAP's cameras to the calibration the refined mesh was made with",
          "[register][data]") {
  REQUIRE_DATA("sceaux/colmap/sparse");
  auto model = io::read_colmap_model(data_path("sceaux/colmap/sparse"));
  const auto mesh = mesh::read_mesh(data_path("sceaux/mesh/scene_mesh_refine.ply"));
  const raycast::Scene scene(mesh);
  const auto report = registration::adjust_to_mesh(scene, model);
  const auto& found = model.cameras.at(1).camera.params();
  CAPTURE(found[0], found[1], found[2], found[3], report.reprojection_after_px, report.surface_median_after);
  CHECK(report.converged);
  // COLMAP's fy/fx of 1.0087 was the mismatch: the mesh's calibration has square pixels.
  CHECK(std::abs(found[1] / found[0] - 1) < 1e-3);
  // The keypoints stay as well explained as COLMAP had them (0.537 px over observations), and the points
  // come onto the surface.
  CHECK(report.reprojection_after_px < 0.55);
  CHECK(report.surface_median_after < 0.5 * report.surface_median_before);
}
