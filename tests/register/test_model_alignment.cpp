#include <catch2/catch.hpp>
#include <random>

#include "register/keypoint_transfer.hpp"
#include "register/model_alignment.hpp"
#include "town_scene.hpp"
#include "test_data.hpp"

using namespace umbra;
using Eigen::Vector3d;
using umbra::testing::ground_only;
using umbra::testing::look_at;
using umbra::testing::town;

namespace {

// Points on the surface seen from cameras on a ring, as an SfM model would have them.
std::vector<registration::PointObservation> surface_points(const raycast::Scene& scene, double noise) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0, noise);
  std::vector<registration::PointObservation> out;
  for (int c = 0; c < 6; ++c) {
    const double a = 2 * M_PI * c / 6;
    const Vector3d eye(12 * std::cos(a), 12 * std::sin(a), 6);
    const Rigid3 world_from_cam = look_at(eye, {0, 1, 1}).inverse();
    for (int i = -20; i <= 20; ++i)
      for (int j = -15; j <= 15; ++j) {
        const Vector3d d = (world_from_cam.rotation * Vector3d(i * 0.02, j * 0.02, 1)).normalized();
        const auto hit = scene.intersect(eye, d);
        if (!hit) continue;
        out.push_back({eye, eye + hit->distance * d + Vector3d(gauss(rng), gauss(rng), gauss(rng)), c});
      }
  }
  return out;
}

registration::Similarity3 known_motion() {
  registration::Similarity3 m;
  m.scale = 1.02;
  m.rotation = Eigen::AngleAxisd(0.01, Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  m.translation = {0.05, -0.03, 0.04};
  return m;
}

registration::Similarity3 inverse(const registration::Similarity3& m) {
  return {1 / m.scale, m.rotation.transpose(), -(m.rotation.transpose() * m.translation) / m.scale};
}

}  // namespace

TEST_CASE("alignment recovers a known similarity between points and surface", "[register]") {
  const auto mesh = town();
  const raycast::Scene scene(mesh);
  const auto truth = known_motion();  // mesh_from_model
  const auto model_from_mesh = inverse(truth);
  for (const double noise : {0.0, 0.01}) {
    auto observations = surface_points(scene, noise);
    REQUIRE(observations.size() > 3000);
    for (auto& o : observations) {
      o.point = model_from_mesh * o.point;
      o.camera_center = model_from_mesh * o.camera_center;
    }
    const auto report = registration::align_points_to_surface(scene, observations);
    CAPTURE(noise, report.iterations, report.median_after, report.uncertainty);
    CHECK(report.converged);
    const auto& found = report.target_from_model;
    const double tolerance = noise == 0 ? 1e-5 : 2e-3;
    CHECK(std::abs(found.scale - truth.scale) < tolerance);
    CHECK((found.rotation - truth.rotation).norm() < tolerance);
    CHECK((found.translation - truth.translation).norm() < 10 * tolerance);
    CHECK(report.median_after < (noise == 0 ? 1e-5 : noise));
    CHECK(report.median_before > 0.02);
    CHECK(report.groups.size() == 6);
    // With noise the stated uncertainty is what the error actually is, within a factor of a few.
    if (noise > 0) CHECK((found.translation - truth.translation).norm() < 20 * report.uncertainty);
  }
}

TEST_CASE("rigid alignment keeps the scale", "[register]") {
  const auto mesh = town();
  const raycast::Scene scene(mesh);
  auto truth = known_motion();
  truth.scale = 1;
  auto observations = surface_points(scene, 0);
  const auto model_from_mesh = inverse(truth);
  for (auto& o : observations) {
    o.point = model_from_mesh * o.point;
    o.camera_center = model_from_mesh * o.camera_center;
  }
  registration::AlignmentOptions options;
  options.similarity = false;
  const auto report = registration::align_points_to_surface(scene, observations, options);
  CHECK(report.target_from_model.scale == 1);
  CHECK((report.target_from_model.translation - truth.translation).norm() < 1e-4);
}

TEST_CASE("alignment refuses what it cannot determine", "[register]") {
  const auto town_mesh = town();
  const raycast::Scene town_scene(town_mesh);
  auto observations = surface_points(town_scene, 0);
  SECTION("a single plane cannot fix a slide along itself") {
    const auto flat = ground_only();
    const raycast::Scene scene(flat);
    std::vector<registration::PointObservation> on_ground;
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j) on_ground.push_back({{0, 0, 10}, {0.5 * i, 0.5 * j, 0}, 0});
    REQUIRE(on_ground.size() > 100);
    CHECK_THROWS_WITH(registration::align_points_to_surface(scene, on_ground), Catch::Contains("unconstrained"));
  }
  SECTION("a model in another frame meets no surface") {
    for (auto& o : observations) {
      o.point += Vector3d(1000, 0, 0);
      o.camera_center += Vector3d(1000, 0, 0);
    }
    CHECK_THROWS_WITH(registration::align_points_to_surface(town_scene, observations), Catch::Contains("same frame"));
  }
  SECTION("too few observations") {
    observations.resize(5);
    CHECK_THROWS_WITH(registration::align_points_to_surface(town_scene, observations), Catch::Contains("at least"));
  }
}

TEST_CASE("a moved camera sees the moved scene exactly as before", "[register]") {
  const auto motion = known_motion();
  const Rigid3 cam = look_at({5, -7, 3}, {0, 0, 1});
  for (const Vector3d& x : {Vector3d(0, 0, 0), Vector3d(1, 2, 3), Vector3d(-2, 0.5, 1)}) {
    const Vector3d before = cam * x, after = registration::moved_camera(cam, motion) * (motion * x);
    CHECK((before / before.z() - after / after.z()).norm() < 1e-12);
  }
}

TEST_CASE("keypoint transfer through the mesh: zero for exact data, signed for a shifted mesh", "[register]") {
  const auto mesh = town();
  const raycast::Scene scene(mesh);
  // Surface points seen by at least two of four cameras become tracks with exact keypoints.
  std::vector<Rigid3> poses;
  for (int c = 0; c < 4; ++c) poses.push_back(look_at({10 - 1.5 * c, -9, 5}, {0, 1, 1}));
  std::vector<Vector3d> points;
  for (const auto& o : surface_points(scene, 0)) points.push_back(o.point);
  const io::ColmapModel model = umbra::testing::observed_model(
      scene, camera::Camera(camera::Model::Pinhole, 800, 600, {700, 700, 400, 300}), poses, points);
  REQUIRE(model.points3d.size() > 500);
  const auto exact = registration::transfer_keypoints(scene, model);
  CHECK(exact.overall.transfers > 1000);
  CHECK(exact.overall.median_error < 1e-4);  // float ray hits
  // Cameras raised by 0.05 see the surface lower in the image; the check sees the shift with its sign.
  io::ColmapModel raised = model;
  for (auto& [id, image] : raised.images) image.cam_from_world.translation -= image.cam_from_world.rotation * Vector3d(0, 0, 0.05);
  const auto shifted = registration::transfer_keypoints(scene, raised);
  CHECK(shifted.overall.median_error > 0.5);
}

TEST_CASE("Sceaux: aligning COLMAP's points to the refined mesh removes the transfer bias", "[register][data]") {
  REQUIRE_DATA("sceaux/colmap/sparse");
  auto model = io::read_colmap_model(data_path("sceaux/colmap/sparse"));
  const auto mesh = mesh::read_mesh(data_path("sceaux/mesh/scene_mesh_refine.ply"));
  const raycast::Scene scene(mesh);
  const auto before = registration::transfer_keypoints(scene, model);
  std::vector<registration::PointObservation> observations;
  for (const auto& [id, image] : model.images)
    for (const auto& p : image.points2d)
      if (p.point3d_id != io::kNoPoint3D)
        observations.push_back({camera_center(image.cam_from_world), model.points3d.at(p.point3d_id).xyz, 0});
  const auto report = registration::align_points_to_surface(scene, observations);
  CHECK(report.converged);
  CHECK(report.median_after < 0.8 * report.median_before);
  for (auto& [id, image] : model.images)
    image.cam_from_world = registration::moved_camera(image.cam_from_world, report.target_from_model);
  const auto after = registration::transfer_keypoints(scene, model);
  double worst_before = 0, worst_after = 0;
  for (const auto& [id, s] : before.per_image) worst_before = std::max({worst_before, std::abs(s.median_dx), std::abs(s.median_dy)});
  for (const auto& [id, s] : after.per_image) worst_after = std::max({worst_after, std::abs(s.median_dx), std::abs(s.median_dy)});
  CAPTURE(worst_before, worst_after, report.target_from_model.scale);
  CHECK(worst_before > 0.5);  // the data's camera-centre alignment leaves 0.78 px in 100_7110
  CHECK(worst_after < 0.1);
  CHECK(after.overall.median_error < before.overall.median_error);
}
