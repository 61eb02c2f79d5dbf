#pragma once
// Map coordinate systems of georeferenced products: UTM (zone from the position or given, WGS84) or geographic
// WGS84 longitude/latitude in degrees; conversions through GeographicLib.
#include <Eigen/Core>
#include <string>

#include "geo/frame.hpp"

namespace umbra::geo {

struct Crs {
  enum class Kind { Utm, Geographic };
  Kind kind = Kind::Geographic;
  int zone = 0;       // UTM zone 1..60
  bool north = true;  // UTM hemisphere

  static Crs utm_for(const Geodetic& g);  // the standard zone of a position (GeographicLib's rules)
  static Crs utm(int zone, bool north);
  static Crs geographic();
  int epsg() const;          // 326zz / 327zz / 4326
  std::string name() const;  // "WGS 84 / UTM zone 36N" etc.

  // Map coordinates (easting, northing in metres; or lon, lat in degrees) of a geodetic position and back.
  Eigen::Vector2d from_geodetic(const Geodetic& g) const;
  Geodetic to_geodetic(const Eigen::Vector2d& xy, double h_m) const;
};

// A north-up grid of square cells in a CRS: cell (i, j) spans x0 + [i, i+1)·cell, y0 - [j, j+1)·cell.
struct MapGrid {
  Crs crs;
  double x0 = 0, y0 = 0;  // upper-left corner of the upper-left cell
  double cell = 1;        // metres (UTM) or degrees (geographic)
  int width = 0, height = 0;

  Eigen::Vector2d cell_centre(double i, double j) const { return {x0 + (i + 0.5) * cell, y0 - (j + 0.5) * cell}; }
};

}  // namespace umbra::geo
