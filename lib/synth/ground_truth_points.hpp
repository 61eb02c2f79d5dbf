#pragma once
// The ground truth of where each pixel looks (what algorithms that correct optical and platform errors are tested
// with): per pixel centre the scene point the sensor sees, its lon/lat/h, and where the same point falls in the
// ideal image of the same acquisition (the sensor without detector offsets, lens field or platform errors).
#include <optional>

#include "core/image.hpp"
#include "geo/frame.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::synth {

struct GroundTruthPoints {
  Image<double> ground;        // x, y, z in the scene's frame (NaN: no model)
  Image<double> geodetic;      // lon, lat (degrees), h (m, WGS84); empty unless the frame is georeferenced
  Image<double> ideal_pixel;   // column, row in the ideal image (NaN where it does not image the point); empty
  Image<float> displacement;  // ideal - actual pixel, the error's effect; empty without an ideal sensor
};

// `faces`: the face layer (face + 1 of the pixel-centre ray's hit, 0: none); `range`: the depth layer (range
// along that ray), the fallback where the face's plane gives no better answer. Each point is the pixel-centre ray
// met with its face's plane in double (raycast::Scene::exact_distance): float ranges are off by 1e-7 of the range,
// 0.1 m from an orbit. Coordinates are double (float64 TIFFs): a float lon/lat is off by 0.2 m.
GroundTruthPoints ground_truth_points(const raycast::Scene& scene, const sensor::Sensor& actual,
                                      const sensor::Sensor* ideal, const Image<std::uint32_t>& faces,
                                      const Image<float>& range, const std::optional<geo::Frame>& frame);

}  // namespace umbra::synth
