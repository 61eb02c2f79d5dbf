#pragma once
// A physical pushbroom sensor fitted to another sensor's model (typically a real satellite image's RPC): a line
// of detectors behind a lens, on a circular orbit, with its pointing, focal length, line period and start time
// found so that its rays meet the same ground points. A real acquisition then becomes a sensor umbra can vary
// (jitter, detector offsets, another orbit) and render: seed §4.1's future sensor, anchored on a real one.
//
// The orbit's altitude and inclination are given (an RPC over a small scene cannot tell a farther sensor with a
// longer lens from a nearer one); the pass direction and a mirrored column order are found by trying each.
#include <nlohmann/json.hpp>
#include <string>

#include "geo/frame.hpp"
#include "io/views.hpp"
#include "sensor/sensor.hpp"

namespace umbra::calibration {

struct PushbroomFitOptions {
  double altitude_m = 700000;
  double inclination_deg = 98.2;
  double pitch_um = 10;            // of the detectors (only focal / pitch is measurable)
  double min_height_m = 0, max_height_m = 100;  // ellipsoidal heights the fit and its check span
  int grid = 9, heights = 3;       // fitting points: grid x grid image positions at `heights` levels
  int check_grid = 15, check_heights = 5;
  int max_iterations = 400;        // Levenberg-Marquardt
};

struct PushbroomFit {
  nlohmann::json sensor, platform;  // the sensor and platform files
  int width = 0, lines = 0;
  double start_time_s = 0;
  std::string direction;            // "ascending" or "descending"
  bool mirrored = false;            // columns run to the platform's right (mounting yaw 180)
  double initial_rms_px = 0, rms_px = 0;       // ray-space residuals of the fitting points
  double check_rms_px = 0, check_max_px = 0;   // exact projections of the check grid against the target's pixels
  std::size_t check_points = 0;
  int iterations = 0;
  bool converged = false;
  std::string termination;
  double seconds = 0;
  nlohmann::json attempts;  // per pass direction and column order tried: the residuals before and after
  nlohmann::json report() const;
  // A views line for the fitted sensor: inline sensor and platform, the target's size and start time.
  io::View view(const std::string& name, const std::string& image) const;
};

// Throws umbra::Error when the frame is not an ENU frame, the target has no rays over the height range, or no
// pass direction gives a solution.
PushbroomFit fit_pushbroom(const sensor::Sensor& target, const geo::Frame& frame, const PushbroomFitOptions& options);

}  // namespace umbra::calibration
