#pragma once
// Planned acquisitions (issue 13's umbra-plan): virtual cameras placed by where they are and what they look at,
// stereo pairs by base-to-height ratio, and camera paths through key frames for sequences. Everything is in the
// scene's frame with its up; cameras follow COLMAP's convention (x right, y down, z forward).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "core/rigid.hpp"
#include "io/views.hpp"

namespace umbra::plan {

// cam_from_world of a camera at `eye` looking at `target`, the image's up toward `up` (not parallel to the
// line of sight). Throws umbra::Error when eye and target coincide or the line of sight is along `up`.
Rigid3 look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

io::View virtual_view(const std::string& name, const camera::Camera& camera, const Rigid3& cam_from_world);

// A stereo pair looking at `target` from `distance`, its base `base_to_height` × distance, split evenly about the
// point above the target along `up`, the base horizontal and along `base_direction` (projected on the
// horizontal). Converged: each camera looks at the target; otherwise parallel optical axes looking down (a
// rectified pair, epipolar lines along the rows). Names NAME-left and NAME-right.
struct StereoPair {
  Eigen::Vector3d target{0, 0, 0}, up{0, 0, 1}, base_direction{1, 0, 0};
  double distance = 100, base_to_height = 0.3;
  bool converged = true;  // false: parallel axes, the pair rectified (the disparity is a column difference)
  // Rectified pairs: shift each camera's principal point along the base so that the target images at the image
  // centre in both (a wide base still overlaps; the disparity is 0 at the target's depth). Needs a model with cx.
  bool centred = false;
};
std::vector<io::View> stereo_pair(const std::string& name, const camera::Camera& camera, const StereoPair& pair);

// A camera path through key frames: positions by Catmull-Rom (centripetal ends: the first and last key frames are
// repeated), rotations by slerp between neighbouring key frames (shortest arc), `frames` views evenly in the key
// frames' parameter. Names NAME-0000, NAME-0001, ...
struct KeyFrame {
  Eigen::Vector3d eye, target;
};
std::vector<io::View> camera_path(const std::string& name, const camera::Camera& camera, const std::vector<KeyFrame>& keys,
                                  const Eigen::Vector3d& up, int frames);

// An along-track pushbroom stereo pair: the same sensor on the same platform, pitched forward then backward by
// `pitch_deg`, each image centred on `target` (views NAME-forward, NAME-backward; camera model SENSOR with the
// sensor file's path and the platform inline). Throws umbra::Error naming the platform file when it has a
// pointing rate or pitch of its own (the pair would not be what was asked).
std::vector<io::View> along_track_pair(const std::string& name, const std::string& sensor_path,
                                       const nlohmann::json& platform, const std::string& platform_where, int lines,
                                       double pitch_deg, const Eigen::Vector3d& target);

}  // namespace umbra::plan
