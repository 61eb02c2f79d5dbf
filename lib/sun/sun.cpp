#include "sun/sun.hpp"

#include <erfa.h>
#include <erfam.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>

#include "core/error.hpp"

namespace umbra::sun {

namespace {

constexpr double kAuMetres = 149597870700.0;
constexpr double kLightAuPerDay = 173.1446326846693;  // speed of light in au/day
constexpr double kSunRadiusDeg = 0.26667;              // SPA's apparent solar radius

double degrees(double r) { return r * 180 / M_PI; }
double radians(double d) { return d * M_PI / 180; }

}  // namespace

std::string UtcTime::text() const {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%06.3fZ", year, month, day, hour, minute, second);
  return buffer;
}

UtcTime parse_time(const std::string& text) {
  // Date and time with '-' or ':' in the date (EXIF), 'T' or ' ' between, fractional seconds, zone Z or ±hh[:mm].
  static const std::regex pattern(
      R"(^\s*(\d{4})[-:](\d{2})[-:](\d{2})[T ](\d{2}):(\d{2}):(\d{2}(?:\.\d+)?)\s*(Z|[+-]\d{2}(?::?\d{2})?)?\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, pattern))
    throw Error("time '" + text + "': expected ISO 8601 such as 2003-10-17T12:30:30-07:00 or ...Z");
  if (!m[7].matched) throw Error("time '" + text + "': give the time zone (Z for UTC, or +hh:mm)");
  int year = std::stoi(m[1]), month = std::stoi(m[2]), day = std::stoi(m[3]), hour = std::stoi(m[4]),
      minute = std::stoi(m[5]);
  double second = std::stod(m[6]);
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second >= 61)
    throw Error("time '" + text + "': a field is out of range");
  int zone_minutes = 0;
  const std::string zone = m[7];
  if (zone != "Z") {
    const int sign = zone[0] == '-' ? -1 : 1;
    const std::string digits = std::regex_replace(zone.substr(1), std::regex(":"), "");
    const int hh = std::stoi(digits.substr(0, 2)), mm = digits.size() >= 4 ? std::stoi(digits.substr(2, 2)) : 0;
    if (hh > 14 || mm > 59) throw Error("time '" + text + "': time zone out of range");
    zone_minutes = sign * (hh * 60 + mm);
  }
  // Apply the zone on the time of day in seconds, then roll the date by whole days through a Julian day number
  // (exact: no fraction of a day goes through floating point).
  double seconds = hour * 3600.0 + minute * 60.0 + second - zone_minutes * 60.0;
  const int day_shift = int(std::floor(seconds / 86400.0));
  seconds -= day_shift * 86400.0;
  double d1 = 0, d2 = 0;
  if (eraCal2jd(year, month, day, &d1, &d2) != 0) throw Error("time '" + text + "': not a calendar date");
  int iy, im, id;
  double fd;
  if (eraJd2cal(d1, d2 + day_shift, &iy, &im, &id, &fd) != 0) throw Error("time '" + text + "': out of range");
  UtcTime t{iy, im, id, int(seconds / 3600), 0, 0};
  seconds -= t.hour * 3600.0;
  t.minute = int(seconds / 60);
  t.second = seconds - t.minute * 60.0;
  return t;
}

GeocentricSun geocentric_sun(const UtcTime& time, double seconds_after, const SunOptions& options) {
  double utc1 = 0, utc2 = 0;
  if (eraDtf2d("UTC", time.year, time.month, time.day, time.hour, time.minute, time.second, &utc1, &utc2) < 0)
    throw Error("sun: time " + time.text() + " is not a valid UTC time");
  if (!std::isfinite(seconds_after) || std::abs(seconds_after) > 1e9) throw Error("sun: time offset out of range");
  utc2 += seconds_after / 86400.0;
  double ut11 = 0, ut12 = 0, tt1 = 0, tt2 = 0;
  if (eraUtcut1(utc1, utc2, options.dut1_s, &ut11, &ut12) < 0) throw Error("sun: UT1 conversion failed");
  if (options.delta_t_s) {
    tt1 = ut11;
    tt2 = ut12 + *options.delta_t_s / 86400.0;
  } else {
    double tai1 = 0, tai2 = 0;
    if (eraUtctai(utc1, utc2, &tai1, &tai2) < 0 || eraTaitt(tai1, tai2, &tt1, &tt2) != 0)
      throw Error("sun: TT conversion failed");
  }
  // Earth's heliocentric and barycentric position and velocity (au, au/day; BCRS axes).
  double pvh[2][3], pvb[2][3];
  eraEpv00(tt1, tt2, pvh, pvb);
  double toward[3] = {-pvh[0][0], -pvh[0][1], -pvh[0][2]};
  const double distance = std::sqrt(toward[0] * toward[0] + toward[1] * toward[1] + toward[2] * toward[2]);
  double natural[3] = {toward[0] / distance, toward[1] / distance, toward[2] / distance};
  // Annual aberration with the observer's barycentric velocity (the diurnal part is below 0.0001 degree).
  double v[3] = {pvb[1][0] / kLightAuPerDay, pvb[1][1] / kLightAuPerDay, pvb[1][2] / kLightAuPerDay};
  const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  double apparent[3];
  eraAb(natural, v, distance, std::sqrt(1 - v2), apparent);
  // Celestial to terrestrial (precession-nutation, Earth rotation; polar motion neglected).
  double c2t[3][3];
  eraC2t06a(tt1, tt2, ut11, ut12, 0, 0, c2t);
  double terrestrial[3];
  eraRxp(c2t, apparent, terrestrial);
  return {Eigen::Vector3d(terrestrial[0], terrestrial[1], terrestrial[2]).normalized(), distance};
}

SunPosition sun_position(const UtcTime& time, const geo::Geodetic& where, const SunOptions& options) {
  if (!(std::abs(where.lat_deg) <= 90) || !(std::abs(where.lon_deg) <= 360) || !std::isfinite(where.h_m))
    throw Error("sun: the place is not a valid geodetic position");
  const GeocentricSun sun = geocentric_sun(time, 0, options);
  const double distance = sun.distance_au;
  const double terrestrial[3] = {sun.toward_ecef.x(), sun.toward_ecef.y(), sun.toward_ecef.z()};
  // Topocentric: from the observer's geocentric position, so that the solar parallax (8.8") is in.
  double observer[3];
  if (eraGd2gc(ERFA_WGS84, radians(where.lon_deg), radians(where.lat_deg), where.h_m, observer) != 0)
    throw Error("sun: the observer's position is out of range");
  Eigen::Vector3d d(terrestrial[0] * distance * kAuMetres - observer[0], terrestrial[1] * distance * kAuMetres - observer[1],
                    terrestrial[2] * distance * kAuMetres - observer[2]);
  d.normalize();
  const double phi = radians(where.lat_deg), lambda = radians(where.lon_deg);
  const Eigen::Vector3d east(-std::sin(lambda), std::cos(lambda), 0);
  const Eigen::Vector3d north(-std::sin(phi) * std::cos(lambda), -std::sin(phi) * std::sin(lambda), std::cos(phi));
  const Eigen::Vector3d up(std::cos(phi) * std::cos(lambda), std::cos(phi) * std::sin(lambda), std::sin(phi));
  const Eigen::Vector3d enu(d.dot(east), d.dot(north), d.dot(up));
  SunPosition out;
  out.distance_au = distance;
  out.azimuth_deg = std::fmod(degrees(std::atan2(enu.x(), enu.y())) + 360, 360);
  out.elevation_deg = degrees(std::asin(std::clamp(enu.z(), -1.0, 1.0)));
  // SPA's refraction (Saemundsson's formula with SPA's pressure and temperature scaling), applied while the sun's
  // upper limb can still be lifted above the horizon.
  const double e0 = out.elevation_deg, standard_refraction = 0.5667;
  out.refraction_deg = 0;
  if (e0 >= -(kSunRadiusDeg + standard_refraction))
    out.refraction_deg = (options.pressure_mbar / 1010.0) * (283.0 / (273.0 + options.temperature_c)) * 1.02 /
                         (60.0 * std::tan(radians(e0 + 10.3 / (e0 + 5.11))));
  out.apparent_elevation_deg = e0 + out.refraction_deg;
  out.above_horizon = out.apparent_elevation_deg + kSunRadiusDeg > 0;
  const double el = radians(out.apparent_elevation_deg), az = radians(out.azimuth_deg);
  out.toward_sun_enu = Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  return out;
}

Eigen::Vector3d toward_sun_of_view(const std::string& view_name, const std::optional<std::string>& utc_time,
                                   const std::optional<geo::Frame>& frame, const SunOptions& options) {
  if (!utc_time) throw Error("view '" + view_name + "': no utc_time to place the sun (give the sun's direction)");
  if (!frame || frame->kind() != geo::Frame::Kind::Enu)
    throw Error("view '" + view_name + "': the sun from a time needs an enu frame file (a local frame has no north)");
  const auto position = sun_position(parse_time(*utc_time), frame->origin(), options);
  if (!position.above_horizon)
    throw Error("view '" + view_name + "': the sun is below the horizon at " + *utc_time + ": no direct light");
  return position.toward_sun_enu;
}

Eigen::Vector3d toward_sun_given_or_of_view(const std::vector<double>& given, const std::string& view_name,
                                            const std::optional<std::string>& utc_time,
                                            const std::optional<geo::Frame>& frame) {
  if (given.empty()) return toward_sun_of_view(view_name, utc_time, frame);
  if (given.size() != 3) throw Error("the sun's direction needs 3 numbers (x y z)");
  const Eigen::Vector3d d(given[0], given[1], given[2]);
  if (!(d.norm() > 0) || !d.allFinite()) throw Error("the sun's direction must be a finite non-zero vector");
  return d.normalized();
}

nlohmann::json sun_report(const SunPosition& p, const geo::Geodetic& place, const std::optional<geo::Frame>& frame) {
  nlohmann::json j = {{"azimuth_deg", p.azimuth_deg},
                      {"elevation_deg", p.elevation_deg},
                      {"apparent_elevation_deg", p.apparent_elevation_deg},
                      {"apparent_zenith_deg", 90 - p.apparent_elevation_deg},
                      {"refraction_deg", p.refraction_deg},
                      {"distance_au", p.distance_au},
                      {"above_horizon", p.above_horizon},
                      {"toward_sun_enu", {p.toward_sun_enu.x(), p.toward_sun_enu.y(), p.toward_sun_enu.z()}}};
  if (!p.above_horizon) j["warning"] = "the sun is below the horizon: no direct light";
  if (frame) {
    // The place's east-north-up axes expressed in the frame's axes (they differ by the distance over the
    // Earth's radius; exact through ECEF).
    const auto motion = geo::rigid_between(geo::Frame::ecef(), *frame);
    const double phi = place.lat_deg * M_PI / 180, lambda = place.lon_deg * M_PI / 180;
    const Eigen::Vector3d east(-std::sin(lambda), std::cos(lambda), 0);
    const Eigen::Vector3d north(-std::sin(phi) * std::cos(lambda), -std::sin(phi) * std::sin(lambda), std::cos(phi));
    const Eigen::Vector3d up(std::cos(phi) * std::cos(lambda), std::cos(phi) * std::sin(lambda), std::sin(phi));
    const Eigen::Vector3d ecef = p.toward_sun_enu.x() * east + p.toward_sun_enu.y() * north + p.toward_sun_enu.z() * up;
    const Eigen::Vector3d in_frame = motion->rotation * ecef;
    j["toward_sun_frame"] = {in_frame.x(), in_frame.y(), in_frame.z()};
  }
  return j;
}

nlohmann::json time_based_sun_beside(const Eigen::Vector3d& measured, const std::vector<std::optional<std::string>>& times,
                                     const std::vector<std::string>& names, const std::optional<geo::Frame>& frame,
                                     const SunOptions& options) {
  if (!frame || frame->kind() != geo::Frame::Kind::Enu) return nullptr;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!times[i]) continue;
    const auto p = sun_position(parse_time(*times[i]), frame->origin(), options);
    return {{"view", names[i]}, {"azimuth_deg", p.azimuth_deg}, {"apparent_elevation_deg", p.apparent_elevation_deg},
            {"angle_to_measured_deg", std::acos(std::clamp(measured.dot(p.toward_sun_enu), -1.0, 1.0)) * 180 / M_PI}};
  }
  return nullptr;
}

}  // namespace umbra::sun
