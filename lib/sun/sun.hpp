#pragma once
// Where the sun is, seen from a place on WGS84 at a UTC instant: topocentric azimuth (from north, clockwise) and
// elevation, geometric and apparent (with atmospheric refraction for a pressure and temperature). Ephemeris,
// precession-nutation, Earth rotation and annual aberration from ERFA (IAU 2006/2000A); diurnal parallax from the
// observer's geocentric position; refraction as NREL's SPA has it, so that SPA's published test case is met.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geo/frame.hpp"

namespace umbra::sun {

constexpr double kSunRadiusDeg = 0.26667;  // SPA's apparent solar radius

// A UTC instant, parsed from ISO 8601 with a time zone: 2003-10-17T12:30:30-07:00, ...Z, ...+02:00, and EXIF's
// 2010:10:12 14:43:07 with an explicit zone argument.
struct UtcTime {
  int year, month, day, hour, minute;
  double second;  // UTC fields after applying the zone
  std::string text() const;  // ISO 8601 in UTC, "Z"
};
// Throws umbra::Error naming the text on a malformed or out-of-range time, or a missing zone.
UtcTime parse_time(const std::string& text);

struct SunOptions {
  double pressure_mbar = 1010;
  double temperature_c = 10;
  std::optional<double> delta_t_s;  // TT - UT1; default: from ERFA's leap seconds (TT - UTC) and dut1
  double dut1_s = 0;                // UT1 - UTC
};
// Throws umbra::Error for values no observation has: pressure beyond 0..1200 mbar, temperature beyond
// -100..100 C, |dut1| > 0.9 s, |delta-t| > 1 day.
void check_sun_options(const SunOptions& options);

struct SunPosition {
  double azimuth_deg;             // topocentric, from north, clockwise (east = 90)
  double elevation_deg;           // topocentric, geometric (no refraction)
  double apparent_elevation_deg;  // with refraction
  double refraction_deg;
  double distance_au;
  bool above_horizon;             // the apparent upper limb is above the horizon
  Eigen::Vector3d toward_sun_enu;  // unit, apparent, in the observer's east-north-up axes
};

SunPosition sun_position(const UtcTime& time, const geo::Geodetic& where, const SunOptions& options = {});

// The apparent sun seen from the geocentre `seconds_after` the UTC time: a unit direction in ECEF (ITRS, polar
// motion neglected) and the distance. Its longitude is the subsolar point's, which local solar times count from.
struct GeocentricSun {
  Eigen::Vector3d toward_ecef;
  double distance_au;
};
GeocentricSun geocentric_sun(const UtcTime& time, double seconds_after = 0, const SunOptions& options = {});

// The sun of a view: from its utc_time at the (ENU) frame's origin, as a unit direction in the frame. Throws
// umbra::Error naming the view without a time, with a frame that has no north, or with the sun below the horizon.
Eigen::Vector3d toward_sun_of_view(const std::string& view_name, const std::optional<std::string>& utc_time,
                                   const std::optional<geo::Frame>& frame, const SunOptions& options = {});
// The direction a user gave (x y z, normalised; empty: the view's time as above).
Eigen::Vector3d toward_sun_given_or_of_view(const std::vector<double>& given, const std::string& view_name,
                                            const std::optional<std::string>& utc_time,
                                            const std::optional<geo::Frame>& frame);

// umbra-sun's report of a position: azimuth, elevations, refraction, distance, the direction in ENU and, with a
// georeferenced frame, in the frame's axes (exact through ECEF); a warning when the sun is below the horizon.
nlohmann::json sun_report(const SunPosition& position, const geo::Geodetic& place, const std::optional<geo::Frame>& frame);

// The time-based sun beside a measured direction (ENU frame): which view's time, azimuth, apparent elevation and
// the angle to the measured direction. Null when no view has a time or the frame has no north.
nlohmann::json time_based_sun_beside(const Eigen::Vector3d& measured, const std::vector<std::optional<std::string>>& times,
                                     const std::vector<std::string>& names, const std::optional<geo::Frame>& frame,
                                     const SunOptions& options = {});

}  // namespace umbra::sun
