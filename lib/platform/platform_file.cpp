#include "platform/platform_file.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/json_reader.hpp"

namespace umbra::platform {

using nlohmann::json;

namespace {

Pointing read_pointing(JsonRecord& r) {
  Pointing p;
  if (!r.has("pointing")) return p;
  JsonRecord q = r.object("pointing");
  p.roll_deg = q.number_in_or("roll_deg", -90, 90, 0);
  p.pitch_deg = q.number_in_or("pitch_deg", -90, 90, 0);
  p.yaw_deg = q.number_in_or("yaw_deg", -360, 360, 0);
  p.roll_rate_deg_s = q.number_in_or("roll_rate_deg_s", -90, 90, 0);
  p.pitch_rate_deg_s = q.number_in_or("pitch_rate_deg_s", -90, 90, 0);
  p.yaw_rate_deg_s = q.number_in_or("yaw_rate_deg_s", -90, 90, 0);
  q.warn_unread();
  return p;
}

ErrorSignal read_signal(const json& value, const std::string& where, const std::string& prefix, const std::string& unit) {
  JsonRecord s(value, where, prefix);
  ErrorSignal out;
  out.bias = s.number_or("bias_" + unit, 0);
  out.random_walk = s.number_in_or("random_walk_" + unit + "_per_sqrt_s", 0, 1e9, 0);
  if (s.has("sinusoids")) {
    const json& list = s.array("sinusoids");
    for (std::size_t i = 0; i < list.size(); ++i) {
      JsonRecord w(list[i], s.where(), prefix + "sinusoids[" + std::to_string(i) + "].");
      Sinusoid sine;
      sine.amplitude = w.number("amplitude_" + unit);
      // Attitude and position jitter of real platforms is below a few kHz; far above the line rate it only aliases.
      sine.frequency_hz = w.number_in("frequency_hz", 0, 1e5);
      sine.phase_deg = w.number_or("phase_deg", 0);
      w.warn_unread();
      out.sinusoids.push_back(sine);
    }
  }
  s.warn_unread();
  return out;
}

PlatformErrors read_errors(JsonRecord e) {
  PlatformErrors out;
  out.seed = std::uint64_t(e.integer_in_or("seed", 0, std::int64_t(1) << 60, 1));
  out.walk_step_s = e.number_in_or("walk_step_s", 1e-6, 10, 1e-3);
  auto signal = [&](const char* key, const std::string& unit) {
    return e.has(key) ? read_signal(e.raw(key), e.where(), std::string("errors.") + key + ".", unit) : ErrorSignal{};
  };
  out.roll = signal("roll", "urad");
  out.pitch = signal("pitch", "urad");
  out.yaw = signal("yaw", "urad");
  out.along = signal("along", "m");
  out.across = signal("across", "m");
  out.down = signal("down", "m");
  e.warn_unread();
  return out;
}

// The frame's horizontal north: +y of the frame made horizontal (ENU: north).
Eigen::Vector3d frame_up(const std::optional<geo::Frame>& frame) {
  return frame ? frame->up() : Eigen::Vector3d::UnitZ();
}

std::shared_ptr<const Trajectory> read_flight_line(JsonRecord& r, const std::optional<geo::Frame>& frame) {
  const Eigen::Vector3d start = r.vector3("start");
  const double heading = r.number_in("heading_deg", -360, 360) * M_PI / 180;
  const double speed = r.number_in("speed_m_s", 1e-3, 2e4);  // up to past the escape velocity (11.2 km/s)
  const double climb = r.number_or("climb_m_s", 0);
  const Eigen::Vector3d up = frame_up(frame);
  Eigen::Vector3d north = Eigen::Vector3d::UnitY() - up.y() * up;
  if (north.norm() < 1e-6) north = Eigen::Vector3d::UnitX() - up.x() * up;  // a frame whose up is +y
  north.normalize();
  const Eigen::Vector3d east = north.cross(up);
  const Eigen::Vector3d velocity = speed * (std::cos(heading) * north + std::sin(heading) * east) + climb * up;
  return std::make_shared<FlightLine>(start, velocity, up, read_pointing(r));
}

std::shared_ptr<const Trajectory> read_orbit(JsonRecord& r, const std::optional<geo::Frame>& frame) {
  OrbitSpec spec;
  spec.altitude_m = r.number_in("altitude_m", 1e4, 1e8);
  spec.inclination_deg = r.number_in("inclination_deg", 0.01, 179.99);
  if (r.has("over")) {
    JsonRecord o = r.object("over");
    spec.over_lat_deg = o.number_in("lat", -90, 90);
    spec.over_lon_deg = o.number_in("lon", -180, 360);
    o.warn_unread();
  } else if (frame && frame->kind() == geo::Frame::Kind::Enu) {
    spec.over_lat_deg = frame->origin().lat_deg;
    spec.over_lon_deg = frame->origin().lon_deg;
  } else {
    r.fail("over", "missing: an orbit passes over a place (lat, lon); the default, the frame's origin, needs an "
                   "ENU frame file (--frame)");
  }
  const std::string direction = r.optional_string("direction").value_or("descending");
  if (direction != "ascending" && direction != "descending")
    r.fail("direction", "expected \"ascending\" or \"descending\", got \"" + direction + "\"");
  spec.ascending = direction == "ascending";
  spec.yaw_steering = r.boolean_or("yaw_steering", true);
  if (r.has("local_time_of_node_h") != r.has("epoch_utc"))
    r.fail(r.has("epoch_utc") ? "local_time_of_node_h" : "epoch_utc",
           "missing: a plane from the node's local time needs both local_time_of_node_h and epoch_utc");
  if (r.has("local_time_of_node_h")) {
    spec.local_time_of_node_h = r.number_in("local_time_of_node_h", 0, 23.9999);
    spec.epoch_utc = r.string("epoch_utc");
  }
  spec.pointing = read_pointing(r);
  try {
    return std::make_shared<CircularOrbit>(spec);
  } catch (const Error& e) {
    r.fail(spec.local_time_of_node_h ? "epoch_utc" : "inclination_deg", e.what());
  }
}

std::shared_ptr<const Trajectory> read_samples(JsonRecord& r) {
  const std::string coordinates = r.optional_string("coordinates").value_or("scene");
  if (coordinates != "scene" && coordinates != "ecef")
    r.fail("coordinates", "expected \"scene\" or \"ecef\", got \"" + coordinates + "\"");
  const int order = int(r.integer_in_or("interpolation_order", 2, 16, 8));
  const json& list = r.array("samples");
  std::vector<TrajectorySample> samples;
  for (std::size_t i = 0; i < list.size(); ++i) {
    JsonRecord s(list[i], r.where(), "samples[" + std::to_string(i) + "].");
    TrajectorySample sample;
    sample.t = s.number("t");
    sample.position = s.vector3("position");
    const auto q = s.numbers("attitude", 4);
    sample.world_from_body = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    s.warn_unread();
    samples.push_back(sample);
  }
  return std::make_shared<SampledTrajectory>(std::move(samples),
                                             coordinates == "ecef" ? Coordinates::Ecef : Coordinates::Scene, order,
                                             r.where() + ": samples");
}

}  // namespace

PlatformFile platform_from_json(const json& j, const std::string& where, const std::optional<geo::Frame>& frame) {
  JsonRecord r(j, where);
  const std::string type = r.string("type");
  PlatformFile out;
  if (type == "flight_line") out.nominal = read_flight_line(r, frame);
  else if (type == "orbit") out.nominal = read_orbit(r, frame);
  else if (type == "samples") out.nominal = read_samples(r);
  else r.fail("type", "expected \"flight_line\", \"orbit\" or \"samples\", got \"" + type + "\"");
  if (r.has("errors")) out.errors = read_errors(r.object("errors"));
  r.warn_unread();
  return out;
}

}  // namespace umbra::platform
