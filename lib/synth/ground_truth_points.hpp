#pragma once
// The ground truth of where each pixel looks (what algorithms that correct optical and platform errors are tested
// with): per pixel centre the scene point the sensor sees, its lon/lat/h, and where the same point falls in the
// ideal image of the same acquisition (the sensor without detector offsets, lens field or platform errors).
#include <optional>

#include "core/image.hpp"
#include "geo/frame.hpp"
#include "sensor/sensor.hpp"

namespace umbra::synth {

struct GroundTruthPoints {
  Image<double> ground;        // x, y, z in the scene's frame (NaN: no model)
  Image<double> geodetic;      // lon, lat (degrees), h (m, WGS84); empty unless the frame is georeferenced
  Image<double> ideal_pixel;   // column, row in the ideal image (NaN where it does not image the point); empty
  Image<float> displacement;  // ideal - actual pixel, the error's effect; empty without an ideal sensor
};

// `range`: the depth layer (range along the pixel-centre ray).
// Coordinates are double (float64 TIFFs): a float lon/lat is off by 0.2 m.
GroundTruthPoints ground_truth_points(const sensor::Sensor& actual, const sensor::Sensor* ideal,
                                      const Image<float>& range, const std::optional<geo::Frame>& frame);

}  // namespace umbra::synth
