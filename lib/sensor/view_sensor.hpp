#pragma once
// The sensor of a view (views file line) in the scene's frame.
#include <memory>
#include <optional>

#include "geo/frame.hpp"
#include "io/views.hpp"
#include "sensor/sensor.hpp"

namespace umbra::sensor {

// RPC views need the scene's (ENU) frame; central views ignore it. Throws umbra::Error naming the view.
std::unique_ptr<Sensor> make_sensor(const io::View& view, const std::optional<geo::Frame>& frame);

}  // namespace umbra::sensor
