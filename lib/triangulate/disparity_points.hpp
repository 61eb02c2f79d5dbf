#pragma once
// A stereo algorithm's disparity map turned into what it claims about the scene: each matched pixel's two rays
// (through the cameras the algorithm was given: the nominal ones, not the errors the images were made with)
// meet at the midpoint of their closest approach, and the points become a DSM on a map grid, each cell the
// median height of the points that fall in it (the s2p way: robust to the stray matches a maximum would keep).
#include <Eigen/Core>
#include <vector>

#include "core/image.hpp"
#include "geo/crs.hpp"
#include "geo/frame.hpp"
#include "sensor/sensor.hpp"

namespace umbra::triangulate {

struct TriangulationOptions {
  bool along_rows = false;  // the pair is rectified along columns: (x, y) matches (x, y - d)
  // A pair of rays that pass farther apart than this many of the left pixel's footprints is a false match
  // (or a camera the algorithm was not told about).
  double max_miss_pixels = 1;
};

struct Triangulation {
  std::vector<Eigen::Vector3d> points;  // in the scene's frame
  std::size_t matches = 0;              // finite disparities
  std::size_t outside = 0;              // matched outside the right image
  std::size_t missed = 0;               // rays too far apart
  std::size_t parallel = 0;             // rays too close to parallel, or meeting behind a camera
  double median_miss_pixels = 0;        // of the points kept
};

// Throws umbra::Error when the disparity map's size is not the left sensor's.
Triangulation triangulate_disparity(const Image<float>& disparity, const sensor::Sensor& left,
                                    const sensor::Sensor& right, const TriangulationOptions& options);

struct PointDsm {
  Image<float> dsm;       // NaN where no point fell
  std::size_t in_grid = 0;
};

// Heights above the ellipsoid in the grid's cells (needs a georeferenced frame).
PointDsm rasterise_points(const std::vector<Eigen::Vector3d>& points, const geo::Frame& frame, const geo::MapGrid& grid);

}  // namespace umbra::triangulate
