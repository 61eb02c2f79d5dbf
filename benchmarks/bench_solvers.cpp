// umbra's iterative inverses against their tolerance: error (against the default, converged setting) and time
// per call, with the iterations they took. Lens undistortion per camera model (pixel -> ray), and RPC
// localization (pixel -> ground at a height), started at the RPC's centre (RpcCamera::localize) or from a grid
// of exact neighbours every 16 pixels (what RpcSensor does, RpcCamera::localize_from).
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "camera/camera.hpp"
#include "camera/rpc.hpp"
#include "core/error.hpp"

namespace umbra::bench {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double kTolerances[] = {1e-1, 1e-2, 1e-3, 1e-4, 1e-6, 1e-8, 1e-10, 1e-13};

// Each answer against its reference where the reference has one: the errors, the iterations, and the failures.
struct Errors {
  double worst = 0, sum = 0;
  std::size_t compared = 0, iterations = 0, failed = 0;
  double mean() const { return compared ? sum / double(compared) : 0.0; }
  double mean_iterations() const { return compared ? double(iterations) / double(compared) : 0.0; }
};

template <class Answer, class Reference, class ErrorOf>
Errors errors_of(const std::vector<std::optional<Answer>>& got, const std::vector<std::optional<Reference>>& reference,
                 const ErrorOf& error_of) {
  Errors e;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!reference[i]) continue;
    if (!got[i]) {
      ++e.failed;
      continue;
    }
    const double error = error_of(*got[i], *reference[i]);
    e.worst = std::max(e.worst, error), e.sum += error, ++e.compared, e.iterations += std::size_t(got[i]->iterations);
  }
  return e;
}

void bench_undistortion_model(const char* name, const camera::Camera& cam) {
  std::vector<Eigen::Vector2d> pixels;
  for (int y = 1; y < cam.height(); y += 4)
    for (int x = 1; x < cam.width(); x += 4) pixels.emplace_back(x + 0.5, y + 0.5);
  std::vector<std::optional<Eigen::Vector3d>> reference;
  for (const auto& p : pixels) {
    const auto r = cam.ray_report(p);
    reference.push_back(r ? std::optional<Eigen::Vector3d>(r->direction) : std::nullopt);
  }
  const double focal = cam.params()[0];
  for (const double tolerance : kTolerances) {
    camera::UndistortSettings settings;
    settings.tolerance = tolerance;
    std::vector<std::optional<camera::RayReport>> got(pixels.size());
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < pixels.size(); ++i) got[i] = cam.ray_report(pixels[i], settings);
    const double seconds = since(t0);
    // The angle between the rays, in pixels at the focal length.
    const Errors e = errors_of(got, reference, [&](const camera::RayReport& r, const Eigen::Vector3d& truth) {
      return focal * std::atan2(r.direction.cross(truth).norm(), r.direction.dot(truth));
    });
    std::cout << json{{"bench", "undistortion_tolerance"}, {"model", name}, {"tolerance", tolerance},
                      {"rays", e.compared}, {"failed", e.failed}, {"ns_per_ray", 1e9 * seconds / double(pixels.size())},
                      {"mean_iterations", e.mean_iterations()}, {"mean_error_px", e.mean()}, {"max_error_px", e.worst}}
                     .dump()
              << std::endl;
  }
}

// Ground distance in metres between two (lon, lat) in degrees (locally flat: the errors are small).
double metres_between(const camera::GroundPoint& a, const camera::GroundPoint& b) {
  constexpr double kMetresPerDegree = 111319.49;
  const double east = (a.lon_deg - b.lon_deg) * kMetresPerDegree * std::cos(a.lat_deg * M_PI / 180);
  const double north = (a.lat_deg - b.lat_deg) * kMetresPerDegree;
  return std::hypot(east, north);
}

void bench_rpc_localization(const camera::RpcCamera& rpc) {
  const double height = 0.5 * (rpc.min_height() + rpc.max_height());
  constexpr int kStep = 16;  // RpcSensor's start grid
  const int columns = rpc.width() / kStep + 2, rows = rpc.height() / kStep + 2;
  std::vector<std::optional<camera::GroundPoint>> nodes;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) {
      const auto l = rpc.localize({i * kStep, j * kStep}, height);
      nodes.push_back(l ? std::optional<camera::GroundPoint>(l->ground) : std::nullopt);
    }
  auto start_at = [&](const Eigen::Vector2d& p) -> std::optional<Eigen::Vector2d> {
    const int i = int(p.x() / kStep), j = int(p.y() / kStep);
    const double fu = p.x() / kStep - i, fv = p.y() / kStep - j;
    Eigen::Vector2d s(0, 0);
    for (const auto& [di, dj, w] : {std::tuple{0, 0, (1 - fu) * (1 - fv)}, std::tuple{1, 0, fu * (1 - fv)},
                                    std::tuple{0, 1, (1 - fu) * fv}, std::tuple{1, 1, fu * fv}}) {
      const auto& n = nodes[std::size_t(j + dj) * columns + std::size_t(i + di)];
      if (!n) return std::nullopt;
      s += w * Eigen::Vector2d(n->lon_deg, n->lat_deg);
    }
    return s;
  };
  std::vector<Eigen::Vector2d> pixels;
  for (int y = 3; y < rpc.height(); y += 7)
    for (int x = 5; x < rpc.width(); x += 7) pixels.emplace_back(x + 0.5, y + 0.5);
  std::vector<std::optional<camera::GroundPoint>> reference;
  for (const auto& p : pixels) {
    const auto l = rpc.localize(p, height, 50, 0.0);  // to what double degrees resolve
    reference.push_back(l ? std::optional<camera::GroundPoint>(l->ground) : std::nullopt);
  }
  for (const bool from_grid : {false, true})
    for (const double tolerance : kTolerances) {
      std::vector<std::optional<camera::RpcLocalization>> got(pixels.size());
      const auto t0 = Clock::now();
      for (std::size_t i = 0; i < pixels.size(); ++i) {
        const auto start = from_grid ? start_at(pixels[i]) : std::nullopt;
        got[i] = start ? rpc.localize_from(*start, pixels[i], height, 30, tolerance)
                       : rpc.localize(pixels[i], height, 30, tolerance);
      }
      const double seconds = since(t0);
      const Errors e = errors_of(got, reference, [](const camera::RpcLocalization& l, const camera::GroundPoint& truth) {
        return metres_between(l.ground, truth);
      });
      std::cout << json{{"bench", "rpc_localization_tolerance"}, {"start", from_grid ? "grid" : "centre"},
                        {"tolerance_px", tolerance}, {"points", e.compared}, {"failed", e.failed},
                        {"us_per_point", 1e6 * seconds / double(pixels.size())},
                        {"mean_iterations", e.mean_iterations()}, {"mean_error_m", e.mean()}, {"max_error_m", e.worst}}
                       .dump()
                << std::endl;
    }
}

}  // namespace

void bench_solvers(const camera::RpcCamera& rpc) {
  bench_undistortion_model("OPENCV", camera::Camera(camera::Model::OpenCV, 1000, 800,
                                                    {800, 810, 500, 400, -0.247, 0.294, 0.0015, -0.0041}));
  bench_undistortion_model("FULL_OPENCV", camera::Camera(camera::Model::FullOpenCV, 1000, 800,
                                                         {800, 810, 500, 400, -0.2, 0.05, 0.001, -0.002, 0.01, 0.1,
                                                          0.01, 0.001}));
  bench_undistortion_model("OPENCV_FISHEYE", camera::Camera(camera::Model::OpenCVFisheye, 1000, 800,
                                                            {400, 400, 500, 400, 0.05, -0.01, 0.002, -0.0005}));
  bench_undistortion_model("FOV", camera::Camera(camera::Model::FOV, 1000, 800, {800, 810, 500, 400, 0.8}));
  bench_rpc_localization(rpc);
}

}  // namespace umbra::bench
