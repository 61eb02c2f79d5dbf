#pragma once
// The frame file (DESIGN.md): what "world" means for a scene. A geodetic origin on WGS84 with local
// east-north-up axes in metres (what umbra computes in), UTM easting/northing/ellipsoidal height or ECEF (what
// data often comes in; umbra-georef converts), or a local frame with a stated up axis for scenes that are not
// georeferenced.
//   {"type": "enu", "origin": {"lat": 29.97917, "lon": 31.13417, "h": 60.0}}
//   {"type": "utm", "zone": 36, "hemisphere": "north"}      {"type": "ecef"}
//   {"type": "local", "up": [0, 0, 1], "unit": "unknown"}
#include <Eigen/Core>
#include <GeographicLib/LocalCartesian.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/rigid.hpp"

namespace umbra::geo {

struct Geodetic {
  double lat_deg = 0, lon_deg = 0, h_m = 0;  // WGS84, height above the ellipsoid
};

class Frame {
 public:
  enum class Kind { Local, Enu, Utm, Ecef };

  static Frame local(const Eigen::Vector3d& up, std::string unit = "unknown");
  static Frame enu(const Geodetic& origin);  // throws umbra::Error outside the valid range
  static Frame utm(int zone, bool north);
  static Frame ecef();

  static Frame from_json(const nlohmann::json& j, const std::string& where);
  static Frame read(const std::string& path);
  nlohmann::json to_json() const;
  void write(const std::string& path) const;

  Kind kind() const { return kind_; }
  const Eigen::Vector3d& up() const { return up_; }  // unit vector in frame coordinates
  const std::string& unit() const { return unit_; }
  const Geodetic& origin() const { return origin_; }
  int utm_zone() const { return zone_; }
  bool utm_north() const { return north_; }
  bool georeferenced() const { return kind_ != Kind::Local; }
  // Euclidean in metres, so rigid motions and ray casting keep their meaning (ENU, ECEF; not UTM, whose
  // scale and grid convergence vary).
  bool cartesian() const { return kind_ != Kind::Utm; }

  // Only for georeferenced frames (throw umbra::Error for a local frame).
  Eigen::Vector3d ecef_from_local(const Eigen::Vector3d& x) const;
  Eigen::Vector3d local_from_ecef(const Eigen::Vector3d& ecef) const;
  Geodetic geodetic_from_local(const Eigen::Vector3d& x) const;
  Eigen::Vector3d local_from_geodetic(const Geodetic& g) const;

 private:
  Kind kind_ = Kind::Local;
  Eigen::Vector3d up_{0, 0, 1};
  std::string unit_ = "unknown";
  Geodetic origin_;
  int zone_ = 0;
  bool north_ = true;
  std::shared_ptr<const GeographicLib::LocalCartesian> enu_;  // built once: conversions are per pixel
  void require_georeferenced(const char* what) const;
};

// A point of frame `from` in frame `to` (both georeferenced).
Eigen::Vector3d convert(const Frame& from, const Frame& to, const Eigen::Vector3d& x);
// The rigid motion to_from_from between two Cartesian georeferenced frames (ENU, ECEF); nothing when either is
// UTM (a map projection is not rigid) or local.
std::optional<Rigid3> rigid_between(const Frame& from, const Frame& to);

// WGS84 geodetic <-> Earth-centred Earth-fixed, metres.
Eigen::Vector3d ecef_from_geodetic(const Geodetic& g);
Geodetic geodetic_from_ecef(const Eigen::Vector3d& ecef);

}  // namespace umbra::geo
