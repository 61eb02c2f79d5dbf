#pragma once
// A central camera (any COLMAP model with a perspective or fisheye lens, within 90 degrees of its axis) written as
// an area-detector sensor file on a platform: square detectors of a chosen pitch, the focal length fx·pitch, and
// everything else the model does (fy ≠ fx, distortion) as the lens field's grid, sampled from the model's own
// rays and interpolated bicubically. The camera can then be varied like any sensor (rolling shutter, platform
// motion and errors). The error of the grid is measured against the model's rays.
#include <nlohmann/json.hpp>

#include "camera/camera.hpp"
#include "core/rigid.hpp"
#include "io/views.hpp"

namespace umbra::calibration {

struct FrameSensorFit {
  nlohmann::json sensor, platform;
  int nodes_x = 0, nodes_y = 0;
  double max_error_px = 0, rms_error_px = 0;  // of the sensor's rays against the camera's, over every 4th pixel
  nlohmann::json report() const;
  io::View view(const std::string& name, const std::string& image) const;
};

// `nodes`: grid nodes across the detector's width. Throws umbra::Error where the camera has no ray at a node
// (a fisheye beyond 90 degrees).
FrameSensorFit frame_sensor_from_camera(const camera::Camera& camera, const Rigid3& cam_from_world,
                                        double pitch_um = 5, int nodes = 41);

}  // namespace umbra::calibration
