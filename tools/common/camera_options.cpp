#include "common/camera_options.hpp"

#include "core/error.hpp"

namespace umbra::cli {

void CameraOptions::add(Command& app) {
  app.add_option("--like", like, "take the intrinsics of this real view");
  app.add_option("--model", model, "COLMAP camera model")->excludes("--like");
  app.add_option("--width", width, "image width")->check(Range(1, 1 << 16));
  app.add_option("--height", height, "image height")->check(Range(1, 1 << 16));
  app.add_option("--focal", focal, "focal length in pixels (SIMPLE_PINHOLE, PINHOLE)")->check(PositiveNumber);
  app.add_option("--params", params, "the model's parameters, in COLMAP's order");
}

camera::Camera CameraOptions::camera(const SceneOptions& scene) const {
  if (!like.empty()) {
    for (const auto& v : scene.read_views())
      if (v.name == like) {
        if (!v.camera) fail(scene.views_path, v.name, "--like needs a central camera (not an RPC or sensor view)");
        return *v.camera;
      }
    fail(scene.views_path, "", "no view named '" + like + "' (--like)");
  }
  const camera::ModelInfo* info = camera::find_model(model);
  if (!info) throw UsageError("--model: unknown camera model '" + model + "'");
  std::vector<double> values = params;
  if (values.empty()) {
    if (info->model != camera::Model::SimplePinhole && info->model != camera::Model::Pinhole)
      throw UsageError("--model " + model + " needs --params (" + info->params_info + ")");
    values = info->model == camera::Model::SimplePinhole ? std::vector<double>{focal, width / 2.0, height / 2.0}
                                                         : std::vector<double>{focal, focal, width / 2.0, height / 2.0};
  }
  return camera::Camera(info->model, width, height, values);
}

}  // namespace umbra::cli
