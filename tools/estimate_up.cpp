// umbra-estimate-up: the up direction of a scene without georeference, from its cameras and its ground.
#include <iostream>

#include "core/error.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "geo/frame.hpp"
#include "geo/up_estimate.hpp"
#include "io/views.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-estimate-up",
                   "Estimates up for a local (not georeferenced) scene: the mean image-up direction of the cameras, the normal\n"
                   "of the dominant near-horizontal surface of the mesh (area-weighted, iterated from the cameras' estimate), and\n"
                   "the direction most nearly perpendicular to the walls' normals; prints them and the angles between them, and\n"
                   "writes a local frame file with the one --frame-up names.");
  app.example("umbra-estimate-up --views demo-out/views.jsonl --mesh demo-out/mesh.ply --frame-out demo-out/frame-local.json \\\n"
              "      --frame-up walls");
  std::string frame_out;
  double max_tilt = 15;
  cli::SceneOptions scene;
  scene.add_views(app, true, "views file (central cameras)");
  scene.add_mesh(app);
  app.add_option("--max-tilt-deg", max_tilt, "faces within this of up count as ground")->check(cli::Range(1.0, 60.0));
  app.add_option("--frame-out", frame_out, "local frame file to write, with the up of --frame-up");
  std::string frame_up = "ground";
  app.add_option("--frame-up", frame_up, "which estimate the frame file takes: ground, walls or cameras")
      ->check(cli::IsMember({"ground", "walls", "cameras"}));
  app.outputs({"--frame-out"});
  return app.run(argc, argv, [&] {
    std::vector<Rigid3> poses;
    for (const auto& v : scene.read_views())
      if (v.camera) poses.push_back(v.cam_from_world);
    if (poses.empty()) fail(scene.views_path, "", "no central cameras");
    const auto cameras = geo::up_from_cameras(poses);
    const mesh::TriangleMesh mesh = mesh::read_mesh(scene.mesh_path);
    const auto ground = geo::up_from_ground(mesh, cameras.up, max_tilt);
    const auto walls = geo::up_from_walls(mesh, ground.up, max_tilt);
    auto angle_of = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
    };
    const double angle = std::atan2(cameras.up.cross(ground.up).norm(), cameras.up.dot(ground.up)) * 180 / M_PI;
    std::cout << nlohmann::json{{"up_from_cameras", {cameras.up.x(), cameras.up.y(), cameras.up.z()}},
                                {"cameras_spread_deg", cameras.spread_deg},
                                {"up_from_ground", {ground.up.x(), ground.up.y(), ground.up.z()}},
                                {"ground_area_fraction", ground.area_fraction},
                                {"ground_iterations", ground.iterations},
                                {"angle_between_deg", angle},
                                {"up_from_walls", {walls.up.x(), walls.up.y(), walls.up.z()}},
                                {"walls_area_fraction", walls.area_fraction},
                                {"walls_rms_tilt_deg", walls.rms_deg},
                                {"walls_second_spread", walls.second_spread},
                                {"walls_to_ground_deg", angle_of(walls.up, ground.up)},
                                {"walls_to_cameras_deg", angle_of(walls.up, cameras.up)}}
                     .dump(2)
              << '\n';
    if (!frame_out.empty())
      geo::Frame::local(frame_up == "walls" ? walls.up : frame_up == "cameras" ? cameras.up : ground.up).write(frame_out);
  });
}
