#include "geo/frame.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <Eigen/SVD>
#include <cmath>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/json_reader.hpp"
#include "geo/crs.hpp"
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
  f.enu_ = std::make_shared<GeographicLib::LocalCartesian>(origin.lat_deg, origin.lon_deg, origin.h_m,
                                                           GeographicLib::Geocentric::WGS84());
  return f;
}

Frame Frame::utm(int zone, bool north) {
  Crs::utm(zone, north);  // validates the zone
  Frame f;
  f.kind_ = Kind::Utm;
  f.zone_ = zone;
  f.north_ = north;
  f.unit_ = "metre";
  return f;
}

Frame Frame::ecef() {
  Frame f;
  f.kind_ = Kind::Ecef;
  f.unit_ = "metre";
  return f;
}

Frame Frame::from_json(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    throw Error(located(where, "", "type: expected \"enu\", \"utm\", \"ecef\" or \"local\""));
  const std::string type = j["type"].get<std::string>();
  if (type == "enu") {
    if (!j.contains("origin")) throw Error(located(where, "", "origin: missing"));
    const json& o = j["origin"];
    Geodetic g{number(o, "lat", where), number(o, "lon", where), number(o, "h", where)};
    check_geodetic(g, where);
    return enu(g);
  }
  if (type == "utm") {
    const double zone = number(j, "zone", where);
    if (zone != std::floor(zone) || zone < 1 || zone > 60) throw Error(located(where, "", "zone: expected 1..60"));
    if (!j.contains("hemisphere") || !j["hemisphere"].is_string() ||
        (j["hemisphere"] != "north" && j["hemisphere"] != "south"))
      throw Error(located(where, "", "hemisphere: expected \"north\" or \"south\""));
    return utm(int(zone), j["hemisphere"] == "north");
  }
  if (type == "ecef") return ecef();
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
  throw Error(located(where, "", "type: expected \"enu\", \"utm\", \"ecef\" or \"local\", got \"" + type + "\""));
}

Frame Frame::read(const std::string& path) {
  return from_json(read_json_file(path), path);  // the whole file: valid JSON followed by anything is refused
}

json Frame::to_json() const {
  if (kind_ == Kind::Enu)
    return {{"type", "enu"}, {"origin", {{"lat", origin_.lat_deg}, {"lon", origin_.lon_deg}, {"h", origin_.h_m}}}, {"unit", "metre"}};
  if (kind_ == Kind::Utm) return {{"type", "utm"}, {"zone", zone_}, {"hemisphere", north_ ? "north" : "south"}, {"unit", "metre"}};
  if (kind_ == Kind::Ecef) return {{"type", "ecef"}, {"unit", "metre"}};
  return {{"type", "local"}, {"up", {up_.x(), up_.y(), up_.z()}}, {"unit", unit_}};
}

void Frame::write(const std::string& path) const {
  TextOutput out(path);
  out.stream() << to_json().dump(2) << '\n';
  out.commit();
}

void Frame::require_georeferenced(const char* what) const {
  if (kind_ == Kind::Local) throw Error(std::string(what) + ": the frame is local (not georeferenced)");
}

Eigen::Vector3d Frame::ecef_from_local(const Eigen::Vector3d& x) const {
  require_georeferenced("ecef_from_local");
  if (kind_ == Kind::Ecef) return x;
  return ecef_from_geodetic(geodetic_from_local(x));
}

Eigen::Vector3d Frame::local_from_ecef(const Eigen::Vector3d& ecef) const {
  require_georeferenced("local_from_ecef");
  if (kind_ == Kind::Ecef) return ecef;
  return local_from_geodetic(geodetic_from_ecef(ecef));
}

Geodetic Frame::geodetic_from_local(const Eigen::Vector3d& x) const {
  require_georeferenced("geodetic_from_local");
  Geodetic g;
  if (kind_ == Kind::Enu) {
    enu_->Reverse(x.x(), x.y(), x.z(), g.lat_deg, g.lon_deg, g.h_m);
  } else if (kind_ == Kind::Ecef) {
    g = geodetic_from_ecef(x);
  } else {
    g = Crs::utm(zone_, north_).to_geodetic({x.x(), x.y()}, x.z());
  }
  return g;
}

Eigen::Vector3d Frame::local_from_geodetic(const Geodetic& g) const {
  require_georeferenced("local_from_geodetic");
  Eigen::Vector3d x;
  if (kind_ == Kind::Enu) {
    enu_->Forward(g.lat_deg, g.lon_deg, g.h_m, x.x(), x.y(), x.z());
  } else if (kind_ == Kind::Ecef) {
    x = ecef_from_geodetic(g);
  } else {
    x << Crs::utm(zone_, north_).from_geodetic(g), g.h_m;
  }
  return x;
}

Eigen::Vector3d convert(const Frame& from, const Frame& to, const Eigen::Vector3d& x) {
  if (from.kind() == Frame::Kind::Utm || to.kind() == Frame::Kind::Utm)
    return to.local_from_geodetic(from.geodetic_from_local(x));
  return to.local_from_ecef(from.ecef_from_local(x));
}

std::optional<Rigid3> rigid_between(const Frame& from, const Frame& to) {
  if (!from.georeferenced() || !to.georeferenced() || !from.cartesian() || !to.cartesian()) return std::nullopt;
  // Both maps are rigid, so the images of the origin and the unit axes give the motion exactly (in double).
  const Eigen::Vector3d origin = convert(from, to, Eigen::Vector3d::Zero());
  Eigen::Matrix3d rotation;
  for (int axis = 0; axis < 3; ++axis) rotation.col(axis) = convert(from, to, Eigen::Vector3d::Unit(axis)) - origin;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  rotation = svd.matrixU() * svd.matrixV().transpose();  // the nearest rotation: removes rounding of the axes
  return Rigid3{Eigen::Quaterniond(rotation).normalized(), origin};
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
