#include "sensor/view_sensor.hpp"

#include "core/error.hpp"

namespace umbra::sensor {

std::unique_ptr<Sensor> make_sensor(const io::View& view, const std::optional<geo::Frame>& frame) {
  if (view.camera) return std::make_unique<CentralSensor>(*view.camera, view.cam_from_world);
  if (!view.rpc) throw Error("view '" + view.name + "' has no camera");
  if (!frame)
    throw Error("view '" + view.name + "' has an RPC camera: give the scene's frame file (--frame) so that its "
                "geodetic coordinates can be put in the scene");
  return std::make_unique<RpcSensor>(*view.rpc, *frame, view.rpc_image_shift);
}

}  // namespace umbra::sensor
