#pragma once
// The sensor of a view (views file line) in the scene's frame.
#include <memory>
#include <optional>

#include "geo/frame.hpp"
#include "io/views.hpp"
#include "sensor/sensor.hpp"

namespace umbra::sensor {

// With the sensor's and platform's errors as the files give them, or without any (the ideal image of the same
// acquisition: same platform path and start time, no detector offsets, lens field or platform errors).
enum class SensorErrors { AsGiven, None };

// RPC views and platforms in ECEF need the scene's (ENU or ECEF) frame; central views ignore it. Throws
// umbra::Error naming the view.
std::unique_ptr<Sensor> make_sensor(const io::View& view, const std::optional<geo::Frame>& frame,
                                    SensorErrors errors = SensorErrors::AsGiven);

}  // namespace umbra::sensor
