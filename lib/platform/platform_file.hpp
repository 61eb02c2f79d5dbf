#pragma once
// The platform file (README "Platform files"): a flight line, an orbit or samples, with pointing and errors.
//   {"type": "flight_line", "start": [x, y, z], "heading_deg": 90, "speed_m_s": 60,
//    "pointing": {"roll_deg": 0, "pitch_deg": 0, "yaw_deg": 0}, "errors": {...}}
//   {"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2, "over": {"lat": .., "lon": ..},
//    "direction": "descending", "yaw_steering": true, ...}
//   {"type": "samples", "coordinates": "ecef" | "scene", "interpolation_order": 8,
//    "samples": [{"t": 0, "position": [x, y, z], "attitude": [w, x, y, z]}, ...]}
//   "errors": {"seed": 7, "walk_step_s": 0.001,
//              "roll": {"bias_urad": 0, "sinusoids": [{"amplitude_urad": 20, "frequency_hz": 50, "phase_deg": 0}],
//                       "random_walk_urad_per_sqrt_s": 5}, "pitch": .., "yaw": ..,
//              "along": {"bias_m": 0, "sinusoids": [{"amplitude_m": ..}], "random_walk_m_per_sqrt_s": ..}, "across", "down"}
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "geo/frame.hpp"
#include "platform/platform_errors.hpp"
#include "platform/trajectory.hpp"

namespace umbra::platform {

struct PlatformFile {
  std::shared_ptr<const Trajectory> nominal;
  PlatformErrors errors;
};

// `frame`: the scene's frame (an orbit's default "over" is its origin; headings are from its north, +y of a local
// frame). Throws umbra::Error naming `where` and the field.
PlatformFile platform_from_json(const nlohmann::json& j, const std::string& where, const std::optional<geo::Frame>& frame);

}  // namespace umbra::platform
