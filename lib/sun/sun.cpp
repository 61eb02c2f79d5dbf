#include "sun/sun.hpp"

#include <erfa.h>
#include <erfam.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <optional>

#include "core/error.hpp"

namespace umbra::sun {

namespace {

constexpr double kAuMetres = 149597870700.0;
constexpr double kLightAuPerDay = 173.1446326846693;  // speed of light in au/day

double degrees(double r) { return r * 180 / M_PI; }
double radians(double d) { return d * M_PI / 180; }

}  // namespace

std::string UtcTime::text() const {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%06.3fZ", year, month, day, hour, minute, second);
  return buffer;
}

namespace {

// A scanner over a time string, without std::regex (whose recursion overflows the stack on long input).
class TimeScanner {
 public:
  explicit TimeScanner(const std::string& text) : text_(text) {}
  void skip_spaces() {
    while (i_ < text_.size() && (text_[i_] == ' ' || text_[i_] == '\t')) ++i_;
  }
  bool at_end() const { return i_ == text_.size(); }
  bool take(char c) {
    if (i_ < text_.size() && text_[i_] == c) return ++i_, true;
    return false;
  }
  bool take_any(const char* chars) {
    if (i_ < text_.size() && std::strchr(chars, text_[i_])) return ++i_, true;
    return false;
  }
  char peek() const { return i_ < text_.size() ? text_[i_] : '\0'; }
  // Exactly n digits, or nothing.
  std::optional<int> digits(int n) {
    int v = 0;
    for (int k = 0; k < n; ++k) {
      if (i_ + std::size_t(k) >= text_.size() || !std::isdigit(static_cast<unsigned char>(text_[i_ + std::size_t(k)])))
        return std::nullopt;
      v = v * 10 + (text_[i_ + std::size_t(k)] - '0');
    }
    i_ += std::size_t(n);
    return v;
  }
  // A fraction's digits after the '.', as a value in [0, 1).
  std::optional<double> fraction() {
    double v = 0, scale = 0.1;
    const std::size_t start = i_;
    for (; i_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i_])); ++i_, scale /= 10) v += (text_[i_] - '0') * scale;
    if (i_ == start) return std::nullopt;
    return v;
  }

 private:
  const std::string& text_;
  std::size_t i_ = 0;
};

// Whether UTC day y-m-d ends with a leap second (ERFA's table of TAI - UTC steps by a second across midnight).
bool ends_with_leap_second(int year, int month, int day) {
  double d1 = 0, d2 = 0, today = 0, tomorrow = 0;
  if (eraCal2jd(year, month, day, &d1, &d2) != 0) return false;
  int ny, nm, nd;
  double fd;
  if (eraJd2cal(d1, d2 + 1, &ny, &nm, &nd, &fd) != 0) return false;
  if (eraDat(year, month, day, 0.5, &today) < 0 || eraDat(ny, nm, nd, 0.5, &tomorrow) < 0) return false;
  return tomorrow - today > 0.5;
}

}  // namespace

UtcTime parse_time(const std::string& text) {
  // Date and time with '-' or ':' in the date (EXIF), 'T' or ' ' between, fractional seconds, zone Z or ±hh[:mm].
  const std::string quoted = text.size() > 64 ? text.substr(0, 64) + "..." : text;
  auto refuse = [&](const std::string& why) -> UtcTime { throw Error("time '" + quoted + "': " + why); };
  if (text.size() > 64) refuse("longer than 64 characters; expected ISO 8601 such as 2003-10-17T12:30:30-07:00");
  TimeScanner in(text);
  in.skip_spaces();
  const auto year = in.digits(4);
  const bool date_sep1 = in.take_any("-:");
  const auto month = in.digits(2);
  const bool date_sep2 = in.take_any("-:");
  const auto day = in.digits(2);
  const bool time_sep = in.take_any("T ");
  const auto hour = in.digits(2);
  const bool c1 = in.take(':');
  const auto minute = in.digits(2);
  const bool c2 = in.take(':');
  const auto whole_second = in.digits(2);
  std::optional<double> fraction = 0.0;
  if (in.take('.')) fraction = in.fraction();
  if (!year || !date_sep1 || !month || !date_sep2 || !day || !time_sep || !hour || !c1 || !minute || !c2 ||
      !whole_second || !fraction)
    refuse("expected ISO 8601 such as 2003-10-17T12:30:30-07:00 or ...Z");
  in.skip_spaces();
  int zone_minutes = 0;
  const bool utc = in.take('Z');
  if (!utc && (in.peek() == '+' || in.peek() == '-')) {
    const int sign = in.peek() == '-' ? -1 : 1;
    in.take_any("+-");
    const auto hh = in.digits(2);
    if (!hh) refuse("expected a time zone such as +02:00");
    in.take(':');
    const auto mm = in.digits(2);
    if (*hh > 14 || mm.value_or(0) > 59) refuse("time zone out of range");
    zone_minutes = sign * (*hh * 60 + mm.value_or(0));
  } else if (!utc) {
    refuse(in.at_end() ? "give the time zone (Z for UTC, or +hh:mm)" : "expected ISO 8601 such as 2003-10-17T12:30:30-07:00 or ...Z");
  }
  in.skip_spaces();
  if (!in.at_end()) refuse("unexpected characters after the time zone");
  const double second = *whole_second + *fraction;
  if (*month < 1 || *month > 12 || *day < 1 || *day > 31 || *hour > 23 || *minute > 59 || second >= 61)
    refuse("a field is out of range");
  // A leap second (ss = 60) is read as the second before it, then put back once its UTC day is known.
  const bool leap = second >= 60;
  // Apply the zone on the time of day in seconds, then roll the date by whole days through a Julian day number
  // (exact: no fraction of a day goes through floating point).
  double seconds = *hour * 3600.0 + *minute * 60.0 + (leap ? second - 1 : second) - zone_minutes * 60.0;
  const int day_shift = int(std::floor(seconds / 86400.0));
  seconds -= day_shift * 86400.0;
  double d1 = 0, d2 = 0;
  if (eraCal2jd(*year, *month, *day, &d1, &d2) != 0) refuse("not a calendar date");
  // UTC, its leap seconds and the Earth's rotation (delta-T) are modelled over two centuries around now: a year
  // 0000 or 9999 is a typing mistake, not a photo.
  if (*year < 1800 || *year > 2200) refuse("year " + std::to_string(*year) + ": expected 1800 to 2200");
  int iy, im, id;
  double fd;
  if (eraJd2cal(d1, d2 + day_shift, &iy, &im, &id, &fd) != 0) refuse("out of range");
  UtcTime t{iy, im, id, int(seconds / 3600), 0, 0};
  seconds -= t.hour * 3600.0;
  t.minute = int(seconds / 60);
  t.second = seconds - t.minute * 60.0;
  if (leap) {
    if (t.hour != 23 || t.minute != 59 || !ends_with_leap_second(t.year, t.month, t.day))
      refuse("second 60 exists only at 23:59:60 UTC on a day that ends with a leap second (" +
             std::string(t.hour == 23 && t.minute == 59 ? "this day has none" : "this is not 23:59 UTC") + ")");
    t.second += 1;
  }
  return t;
}

void check_sun_options(const SunOptions& options) {
  if (!(options.pressure_mbar >= 0 && options.pressure_mbar <= 1200))
    throw Error("sun: pressure " + shown(options.pressure_mbar) + " mbar: expected 0 to 1200");
  if (!(options.temperature_c >= -100 && options.temperature_c <= 100))
    throw Error("sun: temperature " + shown(options.temperature_c) + " C: expected -100 to 100");
  if (!(std::abs(options.dut1_s) <= 0.9)) throw Error("sun: dut1 (UT1 - UTC) must lie within +-0.9 s");
  if (options.delta_t_s && !(std::abs(*options.delta_t_s) <= 86400))
    throw Error("sun: delta-t " + shown(*options.delta_t_s) +
                " s: expected within a day (TT - UT1 is about 69 s in the 2020s)");
}

GeocentricSun geocentric_sun(const UtcTime& time, double seconds_after, const SunOptions& options) {
  double utc1 = 0, utc2 = 0;
  if (eraDtf2d("UTC", time.year, time.month, time.day, time.hour, time.minute, time.second, &utc1, &utc2) < 0)
    throw Error("sun: time " + time.text() + " is not a valid UTC time");
  if (!std::isfinite(seconds_after) || std::abs(seconds_after) > 1e9) throw Error("sun: time offset out of range");
  check_sun_options(options);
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
  if (!(where.h_m >= -1e4 && where.h_m <= 1e5))
    throw Error("sun: height " + shown(where.h_m) + " m: expected -10 km to 100 km above the ellipsoid (the scene's place)");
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
  UtcTime time{};
  try {
    time = parse_time(*utc_time);
  } catch (const Error& e) {
    throw Error("view '" + view_name + "': utc_time: " + e.what());
  }
  const auto position = sun_position(time, frame->origin(), options);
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
