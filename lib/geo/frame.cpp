#include "geo/frame.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace umbra::geo {

using nlohmann::json;

namespace {

void check_geodetic(const Geodetic& g, const std::string& where) {
  if (!(std::abs(g.lat_deg) <= 90)) throw Error(located(where, "", "origin.lat: expected degrees in [-90, 90], got " + std::to_string(g.lat_deg)));
  if (!(std::abs(g.lon_deg) <= 180)) throw Error(located(where, "", "origin.lon: expected degrees in [-180, 180], got " + std::to_string(g.lon_deg)));
  if (!std::isfinite(g.h_m) || std::abs(g.h_m) > 1e7) throw Error(located(where, "", "origin.h: expected metres above the ellipsoid"));
}

double number(const json& j, const char* name, const std::string& where) {
  if (!j.is_object() || !j.contains(name) || !j[name].is_number())
    throw Error(located(where, "", std::string(name) + ": expected a number"));
  return j[name].get<double>();
}

GeographicLib::LocalCartesian local_cartesian(const Geodetic& g) {
  return GeographicLib::LocalCartesian(g.lat_deg, g.lon_deg, g.h_m, GeographicLib::Geocentric::WGS84());
}

}  // namespace

Frame Frame::local(const Eigen::Vector3d& up, std::string unit) {
  if (!up.allFinite() || up.norm() < 1e-12) throw Error("frame: up must be a finite non-zero vector");
  Frame f;
  f.kind_ = Kind::Local;
  f.up_ = up.normalized();
  f.unit_ = std::move(unit);
  return f;
}

Frame Frame::enu(const Geodetic& origin) {
  check_geodetic(origin, "frame");
  Frame f;
  f.kind_ = Kind::Enu;
  f.origin_ = origin;
  f.unit_ = "metre";
  f.up_ = {0, 0, 1};
  return f;
}

Frame Frame::from_json(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    throw Error(located(where, "", "type: expected \"enu\" or \"local\""));
  const std::string type = j["type"].get<std::string>();
  if (type == "enu") {
    if (!j.contains("origin")) throw Error(located(where, "", "origin: missing"));
    const json& o = j["origin"];
    Geodetic g{number(o, "lat", where), number(o, "lon", where), number(o, "h", where)};
    check_geodetic(g, where);
    return enu(g);
  }
  if (type == "local") {
    Eigen::Vector3d up(0, 0, 1);
    if (j.contains("up")) {
      const json& u = j["up"];
      if (!u.is_array() || u.size() != 3 || !u[0].is_number() || !u[1].is_number() || !u[2].is_number())
        throw Error(located(where, "", "up: expected [x, y, z]"));
      up = {u[0].get<double>(), u[1].get<double>(), u[2].get<double>()};
      if (!up.allFinite() || up.norm() < 1e-12) throw Error(located(where, "", "up: must be a finite non-zero vector"));
    }
    std::string unit = "unknown";
    if (j.contains("unit") && j["unit"].is_string()) unit = j["unit"].get<std::string>();
    return local(up, unit);
  }
  throw Error(located(where, "", "type: expected \"enu\" or \"local\", got \"" + type + "\""));
}

Frame Frame::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, "", "cannot open frame file");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    fail(path, "", std::string("not valid JSON: ") + e.what());
  }
  return from_json(j, path);
}

json Frame::to_json() const {
  if (kind_ == Kind::Enu)
    return {{"type", "enu"}, {"origin", {{"lat", origin_.lat_deg}, {"lon", origin_.lon_deg}, {"h", origin_.h_m}}}, {"unit", "metre"}};
  return {{"type", "local"}, {"up", {up_.x(), up_.y(), up_.z()}}, {"unit", unit_}};
}

void Frame::write(const std::string& path) const {
  TextOutput out(path);
  out.stream() << to_json().dump(2) << '\n';
  out.commit();
}

void Frame::require_enu(const char* what) const {
  if (kind_ != Kind::Enu) throw Error(std::string(what) + ": the frame is local (not georeferenced)");
}

Eigen::Vector3d Frame::ecef_from_local(const Eigen::Vector3d& x) const {
  require_enu("ecef_from_local");
  return ecef_from_geodetic(geodetic_from_local(x));
}

Eigen::Vector3d Frame::local_from_ecef(const Eigen::Vector3d& ecef) const {
  require_enu("local_from_ecef");
  const Geodetic g = geodetic_from_ecef(ecef);
  return local_from_geodetic(g);
}

Geodetic Frame::geodetic_from_local(const Eigen::Vector3d& x) const {
  require_enu("geodetic_from_local");
  Geodetic g;
  local_cartesian(origin_).Reverse(x.x(), x.y(), x.z(), g.lat_deg, g.lon_deg, g.h_m);
  return g;
}

Eigen::Vector3d Frame::local_from_geodetic(const Geodetic& g) const {
  require_enu("local_from_geodetic");
  Eigen::Vector3d x;
  local_cartesian(origin_).Forward(g.lat_deg, g.lon_deg, g.h_m, x.x(), x.y(), x.z());
  return x;
}

Eigen::Vector3d ecef_from_geodetic(const Geodetic& g) {
  Eigen::Vector3d x;
  GeographicLib::Geocentric::WGS84().Forward(g.lat_deg, g.lon_deg, g.h_m, x.x(), x.y(), x.z());
  return x;
}

Geodetic geodetic_from_ecef(const Eigen::Vector3d& x) {
  Geodetic g;
  GeographicLib::Geocentric::WGS84().Reverse(x.x(), x.y(), x.z(), g.lat_deg, g.lon_deg, g.h_m);
  return g;
}

}  // namespace umbra::geo
