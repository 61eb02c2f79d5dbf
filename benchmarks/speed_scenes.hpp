#pragma once
// The scenes of the speed benchmark: generated ones (about 400 and about 1M triangles: boxes on a ground) and a
// real one (a mesh and its views' poses), each with pinhole photos, a target camera and a sun, in both umbra's
// form (double, sensors) and the reference loop's (float, local frame).
#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh.hpp"
#include "reference_loop.hpp"
#include "sensor/sensor.hpp"

namespace umbra::bench {

struct PinholePose {
  int width, height;
  double f;
  Eigen::Matrix3d cam_from_world;
  Eigen::Vector3d centre;
};

struct SpeedScene {
  std::string name;
  mesh::TriangleMesh mesh;
  std::vector<PinholePose> photos;
  std::vector<PinholePose> targets;  // the first is the frame's; the rest a camera path for the sequence
  Eigen::Vector3d toward_sun;
};

// Boxes on a wavy ground of `ground_cells` x `ground_cells` squares; 4 photos of 1280 x 960 around the scene,
// a 1000 x 1000 target and a path of `frames` targets circling the scene.
SpeedScene generated_scene(const std::string& name, int ground_cells, int boxes, int frames);
// A real mesh with its views' poses (central cameras) as the photos, each a pinhole of the view's size and
// first focal parameter; the target is the first view's pose at 1000 pixels wide.
SpeedScene real_scene(const std::string& mesh_path, const std::string& views_path, int frames);

std::unique_ptr<sensor::Sensor> umbra_sensor(const PinholePose& p);
reference::Pinhole reference_camera(const PinholePose& p, const LocalOrigin& origin);

}  // namespace umbra::bench
