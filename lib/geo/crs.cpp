#include "geo/crs.hpp"

#include <GeographicLib/UTMUPS.hpp>

#include "core/error.hpp"

namespace umbra::geo {

Crs Crs::utm_for(const Geodetic& g) {
  const int zone = GeographicLib::UTMUPS::StandardZone(g.lat_deg, g.lon_deg);
  if (zone == GeographicLib::UTMUPS::UPS)
    throw Error("UTM: latitude " + std::to_string(g.lat_deg) + " is in the polar (UPS) regions; use a geographic grid");
  return utm(zone, g.lat_deg >= 0);
}

Crs Crs::utm(int zone, bool north) {
  if (zone < 1 || zone > 60) throw Error("UTM: zone must be 1..60, got " + std::to_string(zone));
  Crs c;
  c.kind = Kind::Utm;
  c.zone = zone;
  c.north = north;
  return c;
}

Crs Crs::geographic() { return Crs{}; }

int Crs::epsg() const { return kind == Kind::Geographic ? 4326 : (north ? 32600 : 32700) + zone; }

std::string Crs::name() const {
  if (kind == Kind::Geographic) return "WGS 84";
  return "WGS 84 / UTM zone " + std::to_string(zone) + (north ? "N" : "S");
}

Eigen::Vector2d Crs::from_geodetic(const Geodetic& g) const {
  if (kind == Kind::Geographic) return {g.lon_deg, g.lat_deg};
  double x = 0, y = 0;
  int used_zone = 0;
  bool point_north = true;
  try {
    GeographicLib::UTMUPS::Forward(g.lat_deg, g.lon_deg, used_zone, point_north, x, y, zone);
    // A grid keeps its hemisphere's false northing even where it crosses the equator.
    if (point_north != north) y += north ? -1e7 : 1e7;
  } catch (const GeographicLib::GeographicErr& e) {
    throw Error(std::string("UTM: ") + e.what());
  }
  return {x, y};
}

Geodetic Crs::to_geodetic(const Eigen::Vector2d& xy, double h_m) const {
  if (kind == Kind::Geographic) return {xy.y(), xy.x(), h_m};
  double lat = 0, lon = 0;
  try {
    GeographicLib::UTMUPS::Reverse(zone, north, xy.x(), xy.y(), lat, lon);
  } catch (const GeographicLib::GeographicErr& e) {
    throw Error(std::string("UTM: ") + e.what());
  }
  return {lat, lon, h_m};
}

}  // namespace umbra::geo
