#pragma once
// A virtual camera's intrinsics from the command line: SIMPLE_PINHOLE from a size and a focal length, another
// COLMAP model with its parameters, or a real view's camera (--like, with the views file).
#include "common/command.hpp"
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "common/scene_options.hpp"

namespace umbra::cli {

struct CameraOptions {
  std::string like;
  std::string model = "SIMPLE_PINHOLE";
  int width = 1000, height = 1000;
  std::vector<double> params;
  double focal = 1000;

  void add(Command& app);
  // Throws UsageError for an unknown model or missing parameters; umbra::Error naming the views file for --like.
  camera::Camera camera(const SceneOptions& scene) const;
};

}  // namespace umbra::cli
