// umbra-estimate-up: the up direction of a scene without georeference, from its cameras and its ground.
#include <iostream>

#include "core/error.hpp"
#include "core/tool.hpp"
#include "geo/frame.hpp"
#include "geo/up_estimate.hpp"
#include "io/views.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Estimates up for a local (not georeferenced) scene two ways: the mean image-up direction of the cameras,\n"
      "and the normal of the dominant near-horizontal surface of the mesh (area-weighted, iterated from the\n"
      "cameras' estimate); prints both and the angle between them, and writes a local frame file with the ground's\n"
      "up. Example:\n"
      "  umbra-estimate-up --views views.jsonl --mesh scene.ply --frame-out frame.json",
      "umbra-estimate-up"};
  std::string views_path, mesh_path, frame_out;
  double max_tilt = 15;
  app.add_option("--views", views_path, "views file (central cameras)")->required();
  app.add_option("--mesh", mesh_path, "the model")->required();
  app.add_option("--max-tilt-deg", max_tilt, "faces within this of up count as ground")->check(CLI::Range(1.0, 60.0));
  app.add_option("--frame-out", frame_out, "local frame file to write, with the up of --frame-up");
  std::string frame_up = "ground";
  app.add_option("--frame-up", frame_up, "which estimate the frame file takes: ground, walls or cameras")
      ->check(CLI::IsMember({"ground", "walls", "cameras"}));
  return umbra::run_tool(app, argc, argv, [&] {
    using namespace umbra;
    std::vector<Rigid3> poses;
    for (const auto& v : io::read_views(views_path))
      if (v.camera) poses.push_back(v.cam_from_world);
    if (poses.empty()) fail(views_path, "", "no central cameras");
    const auto cameras = geo::up_from_cameras(poses);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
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
