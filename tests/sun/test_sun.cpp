#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "sun/sun.hpp"

using namespace umbra;

TEST_CASE("NREL SPA's published test case", "[sun]") {
  // Reda & Andreas, NREL/TP-560-34302, Table A5.1: 2003-10-17 12:30:30 at UTC-7, Golden (Colorado).
  sun::SunOptions options;
  options.pressure_mbar = 820;
  options.temperature_c = 11;
  options.delta_t_s = 67;
  const auto p = sun::sun_position(sun::parse_time("2003-10-17T12:30:30-07:00"), {39.742476, -105.1786, 1830.14}, options);
  CHECK(p.azimuth_deg == Approx(194.340241).margin(0.001));
  CHECK(p.elevation_deg == Approx(90 - 50.111622 - (p.apparent_elevation_deg - p.elevation_deg)).margin(0.001));
  CHECK(90 - p.apparent_elevation_deg == Approx(50.111622).margin(0.001));
  CHECK(p.elevation_deg == Approx(39.872046).margin(0.001));
  CHECK(p.above_horizon);
}

TEST_CASE("times with time zones, EXIF form, and bad times", "[sun]") {
  const auto a = sun::parse_time("2003-10-17T12:30:30-07:00");
  CHECK(a.day == 17);
  CHECK(a.hour == 19);
  CHECK(a.minute == 30);
  CHECK(a.second == Approx(30));
  // Sceaux's EXIF time is local summer time (UTC+2); across midnight and a year's end the date rolls over.
  const auto exif = sun::parse_time("2010:10:12 14:43:07+02:00");
  CHECK(exif.hour == 12);
  CHECK(exif.minute == 43);
  const auto late = sun::parse_time("2012-12-31T23:30:00-01:00");
  CHECK(late.year == 2013);
  CHECK(late.month == 1);
  CHECK(late.day == 1);
  CHECK(late.hour == 0);
  CHECK(sun::parse_time("2013-02-08T08:36:09.1Z").second == Approx(9.1));
  CHECK(sun::parse_time("2013-02-08T08:36:00Z").text() == "2013-02-08T08:36:00.000Z");
  CHECK(sun::parse_time("2013-02-08T10:36:00+02:00").text() == "2013-02-08T08:36:00.000Z");
  CHECK(sun::parse_time("2013-02-08T10:36:09.1+0200").hour == 8);
  CHECK_THROWS_WITH(sun::parse_time("2013-02-08T08:36:09"), Catch::Contains("time zone"));
  CHECK_THROWS_WITH(sun::parse_time("2013-13-08T08:36:09Z"), Catch::Contains("out of range"));
  CHECK_THROWS_WITH(sun::parse_time("yesterday"), Catch::Contains("yesterday"));
}

TEST_CASE("polar day and night, the sun below the horizon, the shape of a day", "[sun]") {
  const geo::Geodetic svalbard{78.22, 15.65, 10};
  // Midnight sun at the June solstice: above the horizon at local midnight (about 23:00 UTC).
  const auto midnight = sun::sun_position(sun::parse_time("2020-06-21T23:00:00Z"), svalbard);
  CHECK(midnight.above_horizon);
  CHECK(midnight.elevation_deg > 5);
  CHECK((midnight.azimuth_deg < 10 || midnight.azimuth_deg > 350));  // due north
  // Polar night at the December solstice: below the horizon even at noon, and reported as such.
  const auto noon = sun::sun_position(sun::parse_time("2020-12-21T11:00:00Z"), svalbard);
  CHECK_FALSE(noon.above_horizon);
  CHECK(noon.elevation_deg < -10);
  CHECK(noon.azimuth_deg == Approx(180).margin(10));
  // Night in Giza; then noon, when the sun is due south and highest.
  const geo::Geodetic giza{29.97917, 31.13417, 75};
  CHECK_FALSE(sun::sun_position(sun::parse_time("2013-02-08T22:00:00Z"), giza).above_horizon);
  double best = -90, best_azimuth = 0;
  for (int minute = 9 * 60; minute <= 11 * 60; minute += 2) {
    char t[64];
    std::snprintf(t, sizeof t, "2013-02-08T%02d:%02d:00Z", minute / 60, minute % 60);
    const auto p = sun::sun_position(sun::parse_time(t), giza);
    if (p.elevation_deg > best) {
      best = p.elevation_deg;
      best_azimuth = p.azimuth_deg;
    }
  }
  CHECK(best_azimuth == Approx(180).margin(1));
  CHECK(best == Approx(90 - 29.97917 - 15.0).margin(1));  // declination about -15 degrees on 8 February
  // The Giza data README: elevation about 40, azimuth about 150 at the acquisition.
  const auto acquisition = sun::sun_position(sun::parse_time("2013-02-08T08:36:09.1Z"), giza);
  CHECK(acquisition.elevation_deg == Approx(40).margin(2));
  CHECK(acquisition.azimuth_deg == Approx(150).margin(3));
  // Grazing sun: at the minute the geometric sun crosses the horizon, refraction lifts it by about half a
  // degree (SPA's formula gives 0.48 at 1010 mbar, 10 C), so the apparent sun is already up.
  bool crossed = false;
  for (int minute = 4 * 60; minute <= 6 * 60 && !crossed; ++minute) {
    char t[64];
    std::snprintf(t, sizeof t, "2013-02-08T%02d:%02d:00Z", minute / 60, minute % 60);
    const auto p = sun::sun_position(sun::parse_time(t), giza);
    if (p.elevation_deg < 0) continue;
    CHECK(p.elevation_deg < 0.25);
    CHECK(p.refraction_deg == Approx(0.48).margin(0.05));
    CHECK(p.above_horizon);
    crossed = true;
  }
  CHECK(crossed);
}
