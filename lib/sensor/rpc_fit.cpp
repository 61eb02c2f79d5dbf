#include "sensor/rpc_fit.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "sensor/ray_height.hpp"

namespace umbra::sensor {

namespace {

struct Correspondence {
  geo::Geodetic ground;
  Eigen::Vector2d pixel;  // umbra convention
};

std::vector<Correspondence> sample(const Sensor& sensor, const geo::Frame& frame, const RpcFitOptions& o, double shift) {
  std::vector<Correspondence> out;
  const int n = o.grid, m = o.heights;
  for (int k = 0; k < m; ++k) {
    const double level = m == 1 ? 0.5 : (k + shift) / (m - 1 + 2 * shift);
    const double h = o.min_height_m + (o.max_height_m - o.min_height_m) * std::clamp(level, 0.0, 1.0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d pixel(sensor.width() * std::clamp((i + 0.5 + shift) / (n + 2 * shift), 0.0, 1.0),
                                    sensor.height() * std::clamp((j + 0.5 + shift) / (n + 2 * shift), 0.0, 1.0));
        const auto ray = sensor.ray(pixel);
        if (!ray) continue;
        if (const auto x = point_at_height(*ray, frame, h)) out.push_back({frame.geodetic_from_local(*x), pixel});
      }
  }
  return out;
}

void set_normalisation(camera::RpcCoefficients& rpc, const std::vector<Correspondence>& points) {
  double lo[5] = {INFINITY, INFINITY, INFINITY, INFINITY, INFINITY}, hi[5] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY, -INFINITY};
  for (const auto& c : points) {
    const double v[5] = {c.ground.lon_deg, c.ground.lat_deg, c.ground.h_m, c.pixel.y() - 0.5, c.pixel.x() - 0.5};
    for (int k = 0; k < 5; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
  }
  auto off = [&](int k) { return 0.5 * (lo[k] + hi[k]); };
  auto scale = [&](int k) { return std::max(0.5 * (hi[k] - lo[k]), 1e-9); };
  rpc.lon_off = off(0), rpc.lon_scale = scale(0);
  rpc.lat_off = off(1), rpc.lat_scale = scale(1);
  rpc.height_off = off(2), rpc.height_scale = std::max(scale(2), 1.0);
  rpc.line_off = off(3), rpc.line_scale = scale(3);
  rpc.samp_off = off(4), rpc.samp_scale = scale(4);
}

// One rational polynomial: target = N/D with D's constant term 1; linearised as N - target·D = 0, weighted by
// 1/D of the previous round.
void fit_ratio(const std::vector<std::array<double, 20>>& terms, const std::vector<double>& target,
               const RpcFitOptions& o, bool polynomial, std::array<double, 20>& num, std::array<double, 20>& den) {
  const std::size_t n = terms.size();
  const int unknowns = polynomial ? 20 : 39;
  std::vector<double> weight(n, 1.0);
  den.fill(0);
  den[0] = 1;
  for (int round = 0; round <= o.reweighting_rounds; ++round) {
    Eigen::MatrixXd a(n, unknowns);
    Eigen::VectorXd b(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 20; ++k) a(Eigen::Index(i), k) = weight[i] * terms[i][std::size_t(k)];
      if (!polynomial)
        for (int k = 1; k < 20; ++k) a(Eigen::Index(i), 19 + k) = -weight[i] * target[i] * terms[i][std::size_t(k)];
      b(Eigen::Index(i)) = weight[i] * target[i];
    }
    Eigen::MatrixXd normal = a.transpose() * a;
    const double scale = normal.diagonal().maxCoeff();
    normal.diagonal().array() += o.regularisation * scale;
    const Eigen::VectorXd x = normal.ldlt().solve(a.transpose() * b);
    if (!x.allFinite()) throw Error("RPC fit: the least-squares system is singular");
    for (int k = 0; k < 20; ++k) num[std::size_t(k)] = x(k);
    if (polynomial) return;
    for (int k = 1; k < 20; ++k) den[std::size_t(k)] = x(19 + k);
    for (std::size_t i = 0; i < n; ++i) {
      double d = 0;
      for (int k = 0; k < 20; ++k) d += den[std::size_t(k)] * terms[i][std::size_t(k)];
      weight[i] = std::abs(d) > 1e-12 ? 1 / d : 1;
    }
  }
}

void errors_px(const camera::RpcCamera& camera, const std::vector<Correspondence>& points, double& rms, double& max) {
  double sum = 0;
  max = 0;
  std::size_t n = 0;
  for (const auto& c : points) {
    const auto p = camera.project({c.ground.lon_deg, c.ground.lat_deg, c.ground.h_m});
    const double e = p ? (p->pixel - c.pixel).norm() : INFINITY;
    sum += e * e;
    max = std::max(max, e);
    ++n;
  }
  rms = n ? std::sqrt(sum / double(n)) : NAN;
}

}  // namespace

nlohmann::json RpcFit::json() const {
  return {{"points", points}, {"check_points", check_points}, {"denominators", denominators}, {"fit_rms_px", fit_rms_px}, {"fit_max_px", fit_max_px},
          {"check_rms_px", check_rms_px}, {"check_max_px", check_max_px}, {"seconds", seconds}};
}

RpcFit fit_rpc(const Sensor& sensor, const geo::Frame& frame, const RpcFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!frame.georeferenced() || !frame.cartesian())
    throw Error("RPC fit: the scene's frame must be georeferenced and Cartesian (enu or ecef)");
  // The cubic in height needs 4 levels: on 3 (normalised -1, 0, 1) H³ equals H and the fit cannot tell them apart.
  if (options.grid < 4 || options.heights < 4) throw Error("RPC fit: the grid needs 4 positions per side and 4 heights");
  if (!(options.max_height_m > options.min_height_m)) throw Error("RPC fit: the height range is empty");
  const auto points = sample(sensor, frame, options, 0);
  if (points.size() < 40)  // 39 unknowns per rational polynomial
    throw Error("RPC fit: only " + std::to_string(points.size()) + " rays of the sensor meet the height range");
  RpcFit fit;
  set_normalisation(fit.rpc, points);
  std::vector<std::array<double, 20>> terms;
  std::vector<double> line, samp;
  for (const auto& c : points) {
    terms.push_back(camera::rpc_terms((c.ground.lon_deg - fit.rpc.lon_off) / fit.rpc.lon_scale,
                                      (c.ground.lat_deg - fit.rpc.lat_off) / fit.rpc.lat_scale,
                                      (c.ground.h_m - fit.rpc.height_off) / fit.rpc.height_scale));
    line.push_back((c.pixel.y() - 0.5 - fit.rpc.line_off) / fit.rpc.line_scale);
    samp.push_back((c.pixel.x() - 0.5 - fit.rpc.samp_off) / fit.rpc.samp_scale);
  }
  // Rational where it helps; a discontinuous sensor (butted arrays with a step) can give a rational fit a pole
  // inside the image, where the cubic polynomial stays bounded: the one with the smaller check error is kept.
  const auto check = sample(sensor, frame, options, 0.5);
  fit.points = points.size();
  fit.check_points = check.size();
  for (const bool polynomial : {false, true}) {
    RpcFit candidate = fit;
    fit_ratio(terms, line, options, polynomial, candidate.rpc.line_num, candidate.rpc.line_den);
    fit_ratio(terms, samp, options, polynomial, candidate.rpc.samp_num, candidate.rpc.samp_den);
    const camera::RpcCamera camera(candidate.rpc, sensor.width(), sensor.height());
    errors_px(camera, points, candidate.fit_rms_px, candidate.fit_max_px);
    errors_px(camera, check, candidate.check_rms_px, candidate.check_max_px);
    candidate.denominators = polynomial ? "none (cubic polynomials)" : "rational";
    if (!polynomial || candidate.check_max_px < fit.check_max_px) fit = candidate;
  }
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

}  // namespace umbra::sensor
