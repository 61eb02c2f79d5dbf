#pragma once
// The frame file (DESIGN.md): what "world" means for a scene. Either a geodetic origin on WGS84 with local
// east-north-up axes in metres, or a local frame with a stated up axis for scenes that are not georeferenced.
//   {"type": "enu", "origin": {"lat": 29.97917, "lon": 31.13417, "h": 60.0}}
//   {"type": "local", "up": [0, 0, 1], "unit": "unknown"}
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace umbra::geo {

struct Geodetic {
  double lat_deg = 0, lon_deg = 0, h_m = 0;  // WGS84, height above the ellipsoid
};

class Frame {
 public:
  enum class Kind { Local, Enu };

  static Frame local(const Eigen::Vector3d& up, std::string unit = "unknown");
  static Frame enu(const Geodetic& origin);  // throws umbra::Error outside the valid range

  static Frame from_json(const nlohmann::json& j, const std::string& where);
  static Frame read(const std::string& path);
  nlohmann::json to_json() const;
  void write(const std::string& path) const;

  Kind kind() const { return kind_; }
  const Eigen::Vector3d& up() const { return up_; }  // unit vector in frame coordinates
  const std::string& unit() const { return unit_; }
  const Geodetic& origin() const { return origin_; }

  // Only for ENU frames (throw umbra::Error for a local frame).
  Eigen::Vector3d ecef_from_local(const Eigen::Vector3d& x) const;
  Eigen::Vector3d local_from_ecef(const Eigen::Vector3d& ecef) const;
  Geodetic geodetic_from_local(const Eigen::Vector3d& x) const;
  Eigen::Vector3d local_from_geodetic(const Geodetic& g) const;

 private:
  Kind kind_ = Kind::Local;
  Eigen::Vector3d up_{0, 0, 1};
  std::string unit_ = "unknown";
  Geodetic origin_;
  void require_enu(const char* what) const;
};

// WGS84 geodetic <-> Earth-centred Earth-fixed, metres.
Eigen::Vector3d ecef_from_geodetic(const Geodetic& g);
Geodetic geodetic_from_ecef(const Eigen::Vector3d& ecef);

}  // namespace umbra::geo
