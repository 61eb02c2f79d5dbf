#include <catch2/catch.hpp>
#include <cmath>

#include "camera/camera.hpp"
#include "camera/distortion.hpp"
#include "core/error.hpp"

using umbra::camera::Camera;
using umbra::camera::Model;
using umbra::camera::Distortion;
using umbra::camera::fold_radius;
using umbra::camera::jacobian_positive_radius;
using umbra::camera::undistort;

namespace {

struct Case {
  const char* label;
  Model model;
  std::vector<double> params;
};

constexpr int kWidth = 1000, kHeight = 800;

std::vector<Case> realistic_cases() {
  return {
      {"SIMPLE_PINHOLE", Model::SimplePinhole, {800, 500, 400}},
      {"PINHOLE", Model::Pinhole, {800, 820, 500.5, 399.5}},
      {"SIMPLE_RADIAL", Model::SimpleRadial, {800, 500, 400, -0.1}},
      {"RADIAL", Model::Radial, {800, 500, 400, -0.1, 0.02}},
      {"OPENCV", Model::OpenCV, {800, 810, 500, 400, -0.247, 0.294, 0.0015, -0.0041}},
      {"OPENCV_FISHEYE", Model::OpenCVFisheye, {400, 400, 500, 400, 0.05, -0.01, 0.002, -0.0005}},
      {"FULL_OPENCV", Model::FullOpenCV, {800, 810, 500, 400, -0.2, 0.05, 0.001, -0.002, 0.01, 0.1, 0.01, 0.001}},
      {"FOV", Model::FOV, {800, 810, 500, 400, 0.8}},
      {"SIMPLE_RADIAL_FISHEYE", Model::SimpleRadialFisheye, {400, 500, 400, 0.05}},
      {"RADIAL_FISHEYE", Model::RadialFisheye, {400, 500, 400, 0.05, -0.01}},
      {"THIN_PRISM_FISHEYE", Model::ThinPrismFisheye,
       {400, 410, 500, 400, 0.05, -0.01, 0.001, -0.001, 0.002, -0.0005, 0.001, 0.0005}},
  };
}

std::vector<Case> strong_cases() {
  return {
      {"SIMPLE_RADIAL strong", Model::SimpleRadial, {500, 500, 400, -0.3}},
      {"RADIAL strong", Model::Radial, {500, 500, 400, -0.4, 0.05}},
      {"OPENCV strong", Model::OpenCV, {500, 510, 500, 400, -0.35, 0.08, 0.01, -0.01}},
      {"FULL_OPENCV strong", Model::FullOpenCV, {500, 510, 500, 400, -0.5, 0.1, 0.01, -0.01, -0.02, 0.2, 0.02, 0.0}},
      {"OPENCV_FISHEYE strong", Model::OpenCVFisheye, {300, 300, 500, 400, -0.05, 0.01, -0.002, 0.0001}},
      {"FOV strong", Model::FOV, {400, 400, 500, 400, 1.5}},
      {"FOV small omega", Model::FOV, {800, 800, 500, 400, 0.005}},
      {"RADIAL_FISHEYE strong", Model::RadialFisheye, {300, 500, 400, -0.08, 0.002}},
      {"THIN_PRISM_FISHEYE strong", Model::ThinPrismFisheye,
       {300, 310, 500, 400, -0.05, 0.01, 0.01, -0.01, 0.0, 0.0, 0.01, 0.005}},
  };
}

struct RoundTrip {
  double max_error_px = 0;
  int pixels = 0, with_ray = 0;
};

RoundTrip round_trip(const Camera& cam, int step) {
  RoundTrip rt;
  for (int y = 0; y <= kHeight; y += step)
    for (int x = 0; x <= kWidth; x += step) {
      const Eigen::Vector2d pixel(x, y);
      ++rt.pixels;
      const auto ray = cam.ray(pixel);
      if (!ray) continue;
      ++rt.with_ray;
      REQUIRE(std::abs(ray->norm() - 1) < 1e-12);
      const auto back = cam.project(*ray * 7.5);
      REQUIRE(back);
      rt.max_error_px = std::max(rt.max_error_px, (*back - pixel).norm());
    }
  return rt;
}

// COLMAP 3.8's formulas written out literally, as an independent check of the shared distortion code.
Eigen::Vector2d colmap_project(Model model, const std::vector<double>& p, const Eigen::Vector3d& X) {
  const double u = X.x() / X.z(), v = X.y() / X.z();
  auto fisheye = [&](double r, double theta_d) { return theta_d / r; };
  double x = u, y = v, fx = p[0], fy = p[0], cx = p[1], cy = p[2];
  const double r2 = u * u + v * v;
  switch (model) {
    case Model::OpenCV: {
      fy = p[1]; cx = p[2]; cy = p[3];
      const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
      const double radial = k1 * r2 + k2 * r2 * r2;
      x = u + u * radial + 2 * p1 * u * v + p2 * (r2 + 2 * u * u);
      y = v + v * radial + 2 * p2 * u * v + p1 * (r2 + 2 * v * v);
      break;
    }
    case Model::FullOpenCV: {
      fy = p[1]; cx = p[2]; cy = p[3];
      const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7], k3 = p[8], k4 = p[9], k5 = p[10], k6 = p[11];
      const double r4 = r2 * r2, r6 = r4 * r2;
      const double radial = (1 + k1 * r2 + k2 * r4 + k3 * r6) / (1 + k4 * r2 + k5 * r4 + k6 * r6);
      x = u * radial + 2 * p1 * u * v + p2 * (r2 + 2 * u * u);
      y = v * radial + 2 * p2 * u * v + p1 * (r2 + 2 * v * v);
      break;
    }
    case Model::OpenCVFisheye: {
      fy = p[1]; cx = p[2]; cy = p[3];
      const double r = std::sqrt(r2), t = std::atan(r), t2 = t * t;
      const double td = t * (1 + p[4] * t2 + p[5] * t2 * t2 + p[6] * t2 * t2 * t2 + p[7] * t2 * t2 * t2 * t2);
      x = u * fisheye(r, td);
      y = v * fisheye(r, td);
      break;
    }
    case Model::RadialFisheye: {
      const double r = std::sqrt(r2), t = std::atan(r), t2 = t * t;
      const double td = t * (1 + p[3] * t2 + p[4] * t2 * t2);
      x = u * td / r;
      y = v * td / r;
      break;
    }
    case Model::ThinPrismFisheye: {
      fy = p[1]; cx = p[2]; cy = p[3];
      const double r = std::sqrt(r2), t = std::atan(r);
      const double uu = t * u / r, vv = t * v / r;
      const double s = uu * uu + vv * vv;
      const double radial = p[4] * s + p[5] * s * s + p[8] * s * s * s + p[9] * s * s * s * s;
      x = uu + uu * radial + 2 * p[6] * uu * vv + p[7] * (s + 2 * uu * uu) + p[10] * s;
      y = vv + vv * radial + 2 * p[7] * uu * vv + p[6] * (s + 2 * vv * vv) + p[11] * s;
      break;
    }
    case Model::FOV: {
      fy = p[1]; cx = p[2]; cy = p[3];
      const double w = p[4], r = std::sqrt(r2);
      const double factor = std::atan(r * 2 * std::tan(w / 2)) / (r * w);
      x = u * factor;
      y = v * factor;
      break;
    }
    default:
      throw std::logic_error("no literal formula in this test for that model");
  }
  return {fx * x + cx, fy * y + cy};
}

}  // namespace

TEST_CASE("round trip pixel -> ray -> pixel over the whole image, realistic parameters", "[camera]") {
  for (const auto& c : realistic_cases()) {
    INFO(c.label);
    const Camera cam(c.model, kWidth, kHeight, c.params);
    const RoundTrip rt = round_trip(cam, 5);
    CHECK(rt.with_ray == rt.pixels);  // realistic lenses image every pixel of the frame
    CHECK(rt.max_error_px < 1e-6);
  }
}

TEST_CASE("round trip with strong distortion: where a ray exists it is exact", "[camera]") {
  for (const auto& c : strong_cases()) {
    INFO(c.label);
    const Camera cam(c.model, kWidth, kHeight, c.params);
    const RoundTrip rt = round_trip(cam, 5);
    CHECK(rt.with_ray > rt.pixels / 4);
    CHECK(rt.max_error_px < 1e-6);
  }
}

TEST_CASE("projection matches COLMAP's formulas written out", "[camera]") {
  const std::vector<Eigen::Vector3d> points = {{0.1, -0.2, 1.0}, {-0.4, 0.3, 2.0}, {0.5, 0.45, 1.2}, {1e-9, 0, 1}};
  for (const auto& c : realistic_cases()) {
    if (c.model != Model::OpenCV && c.model != Model::FullOpenCV && c.model != Model::OpenCVFisheye &&
        c.model != Model::RadialFisheye && c.model != Model::ThinPrismFisheye && c.model != Model::FOV)
      continue;
    INFO(c.label);
    const Camera cam(c.model, kWidth, kHeight, c.params);
    for (const auto& X : points) {
      const auto pixel = cam.project(X);
      REQUIRE(pixel);
      CHECK((*pixel - colmap_project(c.model, c.params, X)).norm() < 1e-9);
    }
  }
}

TEST_CASE("points behind a perspective camera have no pixel", "[camera]") {
  for (const auto& c : realistic_cases()) {
    const Camera cam(c.model, kWidth, kHeight, c.params);
    if (cam.projection() != umbra::camera::Projection::Perspective) continue;
    INFO(c.label);
    CHECK_FALSE(cam.project({0.1, 0.1, -1.0}));
    CHECK_FALSE(cam.project({0.1, 0.1, 0.0}));
    CHECK_FALSE(cam.project({std::nan(""), 0.1, 1.0}));
  }
}

TEST_CASE("fold of strong radial distortion: no ray beyond it, the inner sheet inside it", "[camera]") {
  // ρ(r) = r (1 + k r²) with k = -0.3 folds at r = 1/sqrt(0.9); beyond ρ_max no ideal point maps there.
  const double k = -0.3, f = 500, cx = 500, cy = 400;
  const Camera cam(Model::SimpleRadial, kWidth, kHeight, {f, cx, cy, k});
  const double r_fold = 1 / std::sqrt(-3 * k);
  const double rho_max = r_fold * (1 + k * r_fold * r_fold);
  CHECK(cam.fold_radius() == Approx(r_fold).epsilon(1e-9));
  for (double rho = 0.05; rho < 1.0; rho += 0.01) {
    const auto ray = cam.ray({cx + rho * f, cy});
    if (rho < rho_max - 1e-9) {
      REQUIRE(ray);
      CHECK(ray->x() / ray->z() < r_fold);  // the physical root, not the folded one
    } else if (rho > rho_max + 1e-9) {
      CHECK_FALSE(ray);
    }
  }
  // A point beyond the fold would land inside the frame at a false place: it is not imaged.
  CHECK_FALSE(cam.project({1.2 * r_fold, 0, 1}));
  CHECK(cam.project({0.9 * r_fold, 0, 1}));
}

TEST_CASE("fisheye rays beyond 90 degrees", "[camera]") {
  const Camera cam(Model::OpenCVFisheye, kWidth, kHeight, {300, 300, 500, 400, 0.01, -0.001, 0, 0});
  for (double deg : {60.0, 89.0, 90.0, 100.0, 120.0}) {
    INFO(deg);
    const double t = deg * M_PI / 180;
    const Eigen::Vector3d dir(std::sin(t), 0, std::cos(t));
    const auto pixel = cam.project(dir);
    REQUIRE(pixel);
    const auto ray = cam.ray(*pixel);
    REQUIRE(ray);
    CHECK((*ray - dir).norm() < 1e-9);
  }
  CHECK_FALSE(cam.project({0, 0, -1}));  // 180 degrees: no single pixel
  // Perspective models stop at 90 degrees: FOV's atan law cannot image the half space behind.
  const Camera fov(Model::FOV, kWidth, kHeight, {300, 300, 500, 400, 1.0});
  CHECK_FALSE(fov.project({1, 0, -0.1}));
}

TEST_CASE("invalid parameters are rejected with the model's parameter order", "[camera]") {
  CHECK_THROWS_WITH(Camera(Model::OpenCV, 100, 100, {1, 2, 3}), Catch::Contains("OPENCV needs 8 values"));
  CHECK_THROWS_WITH(Camera(Model::Pinhole, 100, 100, {std::nan(""), 1, 1, 1}), Catch::Contains("not a finite"));
  CHECK_THROWS_WITH(Camera(Model::Pinhole, 100, 100, {-1, 1, 1, 1}), Catch::Contains("focal"));
  CHECK_THROWS_WITH(Camera(Model::Pinhole, 0, 100, {1, 1, 1, 1}), Catch::Contains("image size"));
}

TEST_CASE("model table follows COLMAP's ids and names", "[camera]") {
  CHECK(umbra::camera::all_models().size() == 11);
  CHECK(umbra::camera::find_model(4)->name == std::string("OPENCV"));
  CHECK(umbra::camera::find_model("THIN_PRISM_FISHEYE")->colmap_id == 10);
  CHECK(umbra::camera::find_model(11) == nullptr);
  CHECK(umbra::camera::find_model("KANNALA") == nullptr);
}

TEST_CASE("the Jacobian disk checked once gives the per-pixel segment walk's answers", "[camera]") {
  // Tangential and prism terms (OPENCV, THIN_PRISM_FISHEYE-like): undistort() walks the segment from the centre
  // unless the point lies inside the disk jacobian_positive_radius() found. Both must agree everywhere, also
  // beyond the disk and near a fold.
  for (const double k1 : {-0.25, -0.6}) {
    Distortion d;
    d.radial_num = {k1, 0.33, 0, 0};
    d.p1 = 0.0016;
    d.p2 = -0.0003;
    d.sx1 = 0.002;
    const double fold = fold_radius(d, 10);
    const double disk = jacobian_positive_radius(d, fold, 2.0);
    INFO("k1 " << k1 << " fold " << fold << " disk " << disk);
    CHECK(disk > 0.3);
    CHECK(disk < fold);
    int compared = 0, with_inverse = 0;
    for (double u = -1.5; u <= 1.5; u += 0.0137)
      for (double v = -1.2; v <= 1.2; v += 0.0191) {
        const Eigen::Vector2d distorted(u, v);
        const auto walked = undistort(d, distorted, fold);
        const auto shortcut = undistort(d, distorted, fold, {}, disk);
        ++compared;
        REQUIRE(bool(walked) == bool(shortcut));
        if (!walked) continue;
        ++with_inverse;
        CHECK((walked->m - shortcut->m).norm() == 0);
      }
    CHECK(with_inverse > compared / 2);
  }
}
