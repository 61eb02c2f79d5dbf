#include "camera/rpc.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/input_files.hpp"

namespace umbra::camera {

std::array<double, 20> rpc_terms(double l, double p, double h) {
  return {1, l, p, h, l * p, l * h, p * h, l * l, p * p, h * h, p * l * h, l * l * l, l * p * p, l * h * h,
          l * l * p, p * p * p, p * h * h, l * l * h, p * p * h, h * h * h};
}

namespace {

std::array<double, 20> terms(double l, double p, double h) { return rpc_terms(l, p, h); }
// Derivatives of the RPC00B terms in L and P.
std::array<double, 20> terms_dl(double l, double p, double h) {
  return {0, 1, 0, 0, p, h, 0, 2 * l, 0, 0, p * h, 3 * l * l, p * p, h * h, 2 * l * p, 0, 0, 2 * l * h, 0, 0};
}
std::array<double, 20> terms_dp(double l, double p, double h) {
  return {0, 0, 1, 0, l, 0, h, 0, 2 * p, 0, l * h, 0, 2 * l * p, 0, l * l, 3 * p * p, h * h, 0, 2 * p * h, 0};
}
double dot(const std::array<double, 20>& c, const std::array<double, 20>& t) {
  double s = 0;
  for (int i = 0; i < 20; ++i) s += c[std::size_t(i)] * t[std::size_t(i)];
  return s;
}

constexpr double kExtrapolationLimit = 2.0;

}  // namespace

void check_rpc(const RpcCoefficients& rpc, const std::string& where) {
  auto within = [&](const char* field, double v, double most, bool nonzero) {
    if (!std::isfinite(v)) fail(where, field, "RPC value not finite");
    if (nonzero && v == 0) fail(where, field, "an RPC scale must not be zero");
    if (std::abs(v) > most) fail(where, field, "RPC value " + shown(v) + " is beyond " + shown(most));
  };
  within("lat_off", rpc.lat_off, 90, false);
  within("lat_scale", rpc.lat_scale, 90, true);
  within("lon_off", rpc.lon_off, 360, false);
  within("lon_scale", rpc.lon_scale, 180, true);
  within("height_off", rpc.height_off, 1e5, false);
  within("height_scale", rpc.height_scale, 1e5, true);
  within("line_off", rpc.line_off, 1e7, false);
  within("err_bias", rpc.err_bias_m, 1e5, false);  // stated errors beyond 100 km are no statement
  within("err_rand", rpc.err_rand_m, 1e5, false);
  within("line_scale", rpc.line_scale, 1e7, true);
  within("samp_off", rpc.samp_off, 1e7, false);
  within("samp_scale", rpc.samp_scale, 1e7, true);
  for (const auto& [field, c] : {std::pair<const char*, const std::array<double, 20>*>{"line_num", &rpc.line_num},
                                 {"line_den", &rpc.line_den}, {"samp_num", &rpc.samp_num}, {"samp_den", &rpc.samp_den}})
    for (const double v : *c)
      if (!std::isfinite(v)) fail(where, field, "RPC coefficient not finite");
  for (const auto& [field, c] : {std::pair<const char*, const std::array<double, 20>*>{"line_den", &rpc.line_den},
                                 {"samp_den", &rpc.samp_den}})
    if ((*c)[0] == 0)
      fail(where, field, "the denominator's constant term is 0: it vanishes at the centre of the image's ground box");
}

RpcCoefficients read_ossim_geom(const std::string& path) {
  open_input(path, "an RPC file");
  std::ifstream in(path);
  if (!in) fail(path, "", "cannot open the RPC file");
  std::map<std::string, std::string> keys;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon), value = line.substr(colon + 1);
    auto trim = [](std::string& s) {
      s.erase(0, s.find_first_not_of(" \t\r"));
      s.erase(s.find_last_not_of(" \t\r") + 1);
    };
    trim(key);
    trim(value);
    if (!keys.emplace(key, value).second) fail(path, "line " + std::to_string(number), "keyword '" + key + "' repeated");
  }
  if (keys.count("type") && keys["type"] != "ossimRpcModel")
    fail(path, "type", "expected ossimRpcModel, found '" + keys["type"] + "'");
  if (keys.count("polynomial_format") && keys["polynomial_format"] != "B")
    fail(path, "polynomial_format", "only RPC00B (B) is supported, found '" + keys["polynomial_format"] + "'");
  auto number_of = [&](const std::string& key) {
    const auto it = keys.find(key);
    if (it == keys.end()) fail(path, key, "missing");
    std::istringstream ss(it->second);
    double v;
    std::string rest;
    if (!(ss >> v) || (ss >> rest) || !std::isfinite(v)) fail(path, key, "expected a finite number, found '" + it->second + "'");
    return v;
  };
  RpcCoefficients rpc;
  auto read_polynomial = [&](const std::string& name, std::array<double, 20>& c) {
    for (int i = 0; i < 20; ++i) {
      char key[64];
      std::snprintf(key, sizeof key, "%s_coeff_%02d", name.c_str(), i);
      c[std::size_t(i)] = number_of(key);
    }
    for (int i = 20; i < 100; ++i) {
      char key[64];
      std::snprintf(key, sizeof key, "%s_coeff_%02d", name.c_str(), i);
      if (keys.count(key)) fail(path, key, "an RPC00B polynomial has 20 coefficients (00-19)");
    }
  };
  read_polynomial("line_num", rpc.line_num);
  read_polynomial("line_den", rpc.line_den);
  read_polynomial("samp_num", rpc.samp_num);
  read_polynomial("samp_den", rpc.samp_den);
  rpc.line_off = number_of("line_off");
  rpc.line_scale = number_of("line_scale");
  rpc.samp_off = number_of("samp_off");
  rpc.samp_scale = number_of("samp_scale");
  rpc.lat_off = number_of("lat_off");
  rpc.lat_scale = number_of("lat_scale");
  rpc.lon_off = number_of("long_off");
  rpc.lon_scale = number_of("long_scale");
  rpc.height_off = number_of("height_off");
  rpc.height_scale = number_of("height_scale");
  if (keys.count("bias_error")) rpc.err_bias_m = number_of("bias_error");
  if (keys.count("rand_error")) rpc.err_rand_m = number_of("rand_error");
  check_rpc(rpc, path);
  return rpc;
}

RpcCamera::RpcCamera(RpcCoefficients rpc, int width, int height, Eigen::Vector2d crop_offset, bool centre_at_integer)
    : rpc_(rpc), width_(width), height_(height), crop_offset_(crop_offset),
      convention_shift_(centre_at_integer ? 0.5 : 0.0) {
  if (width <= 0 || height <= 0) throw Error("RPC camera: image size must be positive");
}

RpcCoefficients RpcCamera::image_coefficients(const Eigen::Vector2d& image_shift) const {
  RpcCoefficients c = rpc_;
  c.samp_off += convention_shift_ - 0.5 - crop_offset_.x() + image_shift.x();
  c.line_off += convention_shift_ - 0.5 - crop_offset_.y() + image_shift.y();
  return c;
}

RpcCamera::Evaluation RpcCamera::evaluate(double lon, double lat, double h, bool with_jacobian) const {
  const double l = (lon - rpc_.lon_off) / rpc_.lon_scale, p = (lat - rpc_.lat_off) / rpc_.lat_scale,
               z = (h - rpc_.height_off) / rpc_.height_scale;
  const auto t = terms(l, p, z);
  const double ln = dot(rpc_.line_num, t), ld = dot(rpc_.line_den, t), sn = dot(rpc_.samp_num, t), sd = dot(rpc_.samp_den, t);
  Evaluation e{};
  e.finite = std::abs(ld) > 1e-12 && std::abs(sd) > 1e-12;
  if (!e.finite) return e;
  const double row = ln / ld * rpc_.line_scale + rpc_.line_off, col = sn / sd * rpc_.samp_scale + rpc_.samp_off;
  e.pixel = {col + convention_shift_ - crop_offset_.x(), row + convention_shift_ - crop_offset_.y()};
  if (with_jacobian) {
    const auto tl = terms_dl(l, p, z), tp = terms_dp(l, p, z);
    auto ratio_derivative = [](double num, double den, double dnum, double dden) { return (dnum * den - num * dden) / (den * den); };
    e.d_pixel_d_ll(0, 0) = ratio_derivative(sn, sd, dot(rpc_.samp_num, tl), dot(rpc_.samp_den, tl)) * rpc_.samp_scale / rpc_.lon_scale;
    e.d_pixel_d_ll(0, 1) = ratio_derivative(sn, sd, dot(rpc_.samp_num, tp), dot(rpc_.samp_den, tp)) * rpc_.samp_scale / rpc_.lat_scale;
    e.d_pixel_d_ll(1, 0) = ratio_derivative(ln, ld, dot(rpc_.line_num, tl), dot(rpc_.line_den, tl)) * rpc_.line_scale / rpc_.lon_scale;
    e.d_pixel_d_ll(1, 1) = ratio_derivative(ln, ld, dot(rpc_.line_num, tp), dot(rpc_.line_den, tp)) * rpc_.line_scale / rpc_.lat_scale;
  }
  return e;
}

RpcValidity RpcCamera::validity(double lon, double lat, double h) const {
  const double l = (lon - rpc_.lon_off) / rpc_.lon_scale, p = (lat - rpc_.lat_off) / rpc_.lat_scale,
               z = (h - rpc_.height_off) / rpc_.height_scale;
  const double worst = std::max({std::abs(l), std::abs(p), std::abs(z)});
  return worst <= 1 + margin ? RpcValidity::Inside : RpcValidity::Outside;
}

std::optional<RpcPixel> RpcCamera::project(const GroundPoint& g) const {
  const double l = (g.lon_deg - rpc_.lon_off) / rpc_.lon_scale, p = (g.lat_deg - rpc_.lat_off) / rpc_.lat_scale,
               z = (g.height_m - rpc_.height_off) / rpc_.height_scale;
  if (!(std::max({std::abs(l), std::abs(p), std::abs(z)}) <= kExtrapolationLimit)) return std::nullopt;
  const auto e = evaluate(g.lon_deg, g.lat_deg, g.height_m, false);
  if (!e.finite) return std::nullopt;
  return RpcPixel{e.pixel, validity(g.lon_deg, g.lat_deg, g.height_m)};
}

std::optional<RpcLocalization> RpcCamera::localize(const Eigen::Vector2d& pixel, double height_m, int max_iterations,
                                                   double tolerance_px) const {
  return localize_from({rpc_.lon_off, rpc_.lat_off}, pixel, height_m, max_iterations, tolerance_px);
}

std::optional<RpcLocalization> RpcCamera::localize_from(const Eigen::Vector2d& start_lon_lat, const Eigen::Vector2d& pixel,
                                                        double height_m, int max_iterations, double tolerance_px,
                                                        bool with_residual) const {
  if (!std::isfinite(pixel.x()) || !std::isfinite(pixel.y()) || !std::isfinite(height_m)) return std::nullopt;
  if (!(std::abs((height_m - rpc_.height_off) / rpc_.height_scale) <= kExtrapolationLimit)) return std::nullopt;
  if (!start_lon_lat.allFinite()) return std::nullopt;
  Eigen::Vector2d ll = start_lon_lat;
  for (int iteration = 1; iteration <= max_iterations; ++iteration) {
    const auto e = evaluate(ll.x(), ll.y(), height_m, true);
    if (!e.finite) return std::nullopt;
    const Eigen::Vector2d residual = pixel - e.pixel;
    const double det = e.d_pixel_d_ll.determinant();
    if (!(std::abs(det) > 0)) return std::nullopt;
    const Eigen::Vector2d step = e.d_pixel_d_ll.inverse() * residual;
    ll += step;
    const double l = (ll.x() - rpc_.lon_off) / rpc_.lon_scale, p = (ll.y() - rpc_.lat_off) / rpc_.lat_scale;
    if (!(std::max(std::abs(l), std::abs(p)) <= kExtrapolationLimit)) return std::nullopt;
    // The step's effect in pixels: the residual that remains is second order in it. A tolerance finer than
    // what double degrees can resolve here (a few units in the last place of lon and lat, through the
    // Jacobian: 1e-7 px for 3 cm pixels at longitude 120) could never be met; that floor is met instead.
    const double floor_px = 4 * std::numeric_limits<double>::epsilon() *
                            (std::abs(ll.x()) * e.d_pixel_d_ll.col(0).norm() + std::abs(ll.y()) * e.d_pixel_d_ll.col(1).norm());
    const double enough = std::max(tolerance_px, floor_px);
    if ((e.d_pixel_d_ll * step).norm() < enough || residual.norm() < enough) {
      if (!with_residual) return RpcLocalization{{ll.x(), ll.y(), height_m}, validity(ll.x(), ll.y(), height_m), iteration, NAN};
      const auto final_eval = evaluate(ll.x(), ll.y(), height_m, false);
      if (!final_eval.finite) return std::nullopt;
      return RpcLocalization{{ll.x(), ll.y(), height_m}, validity(ll.x(), ll.y(), height_m), iteration,
                             (final_eval.pixel - pixel).norm()};
    }
  }
  return std::nullopt;
}

}  // namespace umbra::camera
