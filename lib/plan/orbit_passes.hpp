#pragma once
// Satellite passes over a target (a revisit series, or cross-track stereo): the same orbit moved across its ground
// track so that a pushbroom looking sideways by exactly each roll angle has the target at its image centre (the
// column by the track's place, the row by the views' centre_on).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geo/frame.hpp"
#include "io/views.hpp"

namespace umbra::plan {

// `platform`: an orbit platform file (its "over" is replaced; "pointing.roll_deg" must not be set). Names
// NAME-pass-1 ... in the order of `rolls_deg`. Throws umbra::Error naming `platform_where` when the platform is not
// an orbit, or when a pass cannot be made to see the target.
std::vector<io::View> orbit_passes(const std::string& name, const std::string& sensor_path, const nlohmann::json& platform,
                                   const std::string& platform_where, int lines, const std::vector<double>& rolls_deg,
                                   const Eigen::Vector3d& target, const geo::Frame& frame);

}  // namespace umbra::plan
