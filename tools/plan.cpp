// umbra-plan: virtual views for acquisitions nobody has made: a camera placed by where it is and what it looks at,
// a stereo pair by base-to-height ratio, an along-track pushbroom pair, an aerial survey block, a camera path
// through key frames (plan/acquisition.hpp, plan/flight_lines.hpp). Writes a views file that umbra-render and
// umbra-itembuf take with --new.
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "common/camera_options.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "core/progress.hpp"
#include "plan/acquisition.hpp"
#include "plan/flight_lines.hpp"
#include "plan/orbit_passes.hpp"

using namespace umbra;

namespace {

Eigen::Vector3d vec(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

struct PlanOptions {
  std::vector<double> eye, target{0, 0, 0}, base{1, 0, 0}, keys, area, up{0, 0, 1}, rolls{-20, 0, 20};
  double distance = 100, ratio = 0.3, pitch_deg = 10, convergence_deg = 0;
  bool rectified = false, centred = false;
  int frames = 60, lines = 1000;
  std::string sensor_path, platform_path;
  plan::SurveyBlock block;
};

using Bounds = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

std::vector<io::View> survey(const std::string& name, const camera::Camera& camera, const std::optional<Bounds>& scene_bounds,
                             PlanOptions o) {
  if (o.area.empty()) {
    if (!scene_bounds) throw UsageError("survey: the area to cover: --area X0 Y0 X1 Y1, or --mesh (its bounds)");
    const auto& [lo, hi] = *scene_bounds;
    o.area = {lo.x(), lo.y(), hi.x(), hi.y()};
    o.block.ground_z = lo.z();
  }
  if (o.area.size() != 4) throw UsageError("--area: X0 Y0 X1 Y1");
  o.block.min = {o.area[0], o.area[1]};
  o.block.max = {o.area[2], o.area[3]};
  const auto s = plan::survey_block(name, camera, o.block);
  summary("survey: " + std::to_string(s.lines) + " lines of " + std::to_string(s.exposures_per_line) + " exposures; footprint " +
      std::to_string(s.footprint_across) + " x " + std::to_string(s.footprint_along) + ", base " + std::to_string(s.base) +
      ", lines " + std::to_string(s.line_spacing) + " apart");
  return s.views;
}

std::vector<io::View> path_views(const std::string& name, const camera::Camera& camera, const PlanOptions& o) {
  if (o.keys.size() < 12 || o.keys.size() % 6 != 0) throw UsageError("--key: at least two key frames of 6 numbers each");
  std::vector<plan::KeyFrame> keys;
  for (std::size_t k = 0; k < o.keys.size(); k += 6)
    keys.push_back({{o.keys[k], o.keys[k + 1], o.keys[k + 2]}, {o.keys[k + 3], o.keys[k + 4], o.keys[k + 5]}});
  return plan::camera_path(name, camera, keys, vec(o.up), o.frames);
}

std::vector<io::View> stereo_views(const std::string& name, const camera::Camera& camera, const PlanOptions& o) {
  plan::StereoPair p;
  p.target = vec(o.target);
  p.up = vec(o.up);
  p.base_direction = vec(o.base);
  p.distance = o.distance;
  p.base_to_height = o.convergence_deg > 0 ? 2 * std::tan(0.5 * o.convergence_deg * M_PI / 180) : o.ratio;
  p.converged = !o.rectified;
  p.centred = o.centred;
  return plan::stereo_pair(name, camera, p);
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-plan",
                   "Writes virtual views (a views file) for acquisitions: a camera at --eye looking at --target, a stereo pair\n"
                   "by base-to-height ratio (converged on the target, or parallel and rectified), an along-track pushbroom\n"
                   "pair, satellite passes over the target at several roll angles, an aerial survey block of flight lines with forward and side overlap, or a camera path through key\n"
                   "frames for a sequence. Cameras are SIMPLE_PINHOLE from --width --height --focal, another COLMAP model\n"
                   "with --model --params, or the intrinsics of a real view (--like with --views).");
  app.example("umbra-plan look-at --eye 12 -20 14 --target 0 0 2 --width 640 --height 480 --focal 600 -o demo-out/plan-one.jsonl");
  app.example("umbra-plan stereo --target 0 0 0 --distance 40 --base-to-height 0.25 --rectified --width 640 --height 480 \\\n"
              "      --focal 700 -o demo-out/plan-pair.jsonl");
  app.example("umbra-plan stereo --mesh demo-out/mesh.ply --distance 40 --convergence-deg 20 --width 640 --height 480 \\\n"
              "      --focal 700 --name converged -o demo-out/plan-converged.jsonl");
  app.example("umbra-plan stereo --target 0 0 0 --distance 3000 --base-to-height 0.3 --rectified --centred --width 800 \\\n"
              "      --height 800 --focal 3000 --name giza -o demo-out/giza-pair.jsonl");
  app.example("umbra-plan along-track --sensor samples/sensors/line-scanner.json --platform samples/sensors/flight-over-sample.json \\\n"
              "      --pitch-deg 15 --lines 800 -o demo-out/plan-along.jsonl");
  app.example("umbra-plan orbit-passes --sensor samples/sensors/pleiades-like.json --platform samples/sensors/orbit-pass-giza.json \\\n"
              "      --frame demo-out/pyramid-frame.json --roll-deg -15 0 15 --lines 1600 --name giza -o demo-out/giza-passes.jsonl");
  app.example("umbra-plan survey --mesh demo-out/mesh.ply --flying-height 30 --forward-overlap 0.6 --side-overlap 0.3 \\\n"
              "      --width 640 --height 480 --focal 600 --name block -o demo-out/plan-survey.jsonl");
  app.example("umbra-plan path --key 30 -30 25 0 0 0 --key 30 30 20 0 0 2 --key -30 30 25 0 0 0 --frames 60 \\\n"
              "      --views demo-out/views.jsonl --like view1.png -o demo-out/plan-path.jsonl");
  cli::SceneOptions scene;
  cli::CameraOptions cam;
  PlanOptions o;
  std::string output = "-", name = "plan";
  scene.add_views(app, false, "views file of the real views (for --like)");
  cam.add(app);
  app.add_option("--up", o.up, "the scene's up")->expected(3);
  app.add_option("--name", name, "name of the view (pairs: NAME-left, NAME-right; paths: NAME-0000 ...)");
  app.add_option("-o,--output", output, "views file ('-': stdout)");
  app.require_subcommand(1);
  app.fallthrough();  // the camera and output options may follow the subcommand
  auto* one = app.add_subcommand("look-at", "one camera at --eye looking at --target");
  one->add_option("--eye", o.eye, "camera centre")->expected(3)->required();
  one->add_option("--target", o.target, "the point it looks at")->expected(3);
  auto* stereo = app.add_subcommand("stereo", "a pair above --target at --distance, base = ratio x distance");
  stereo->add_option("--target", o.target, "the point both look at")->expected(3);
  stereo->add_option("--distance", o.distance, "from the base's middle to the target, along up")->check(cli::PositiveNumber);
  auto* ratio = stereo->add_option("--base-to-height", o.ratio, "base-to-height ratio")->check(cli::PositiveNumber);
  stereo->add_option("--convergence-deg", o.convergence_deg, "or the angle between the two lines of sight at the target")
      ->check(cli::Range(0.01, 170.0))->excludes(ratio);
  stereo->add_option("--base-direction", o.base, "direction of the base (made horizontal)")->expected(3);
  stereo->add_flag("--rectified", o.rectified, "parallel optical axes looking down (disparity = column difference)");
  stereo->add_flag("--centred", o.centred, "rectified: principal points shifted so the target is at both images' centre")
      ->needs("--rectified");
  auto* along = app.add_subcommand("along-track", "a pushbroom stereo pair: one pass looking forward, then backward");
  along->add_option("--sensor", o.sensor_path, "sensor file (pushbroom)")->required();
  along->add_option("--platform", o.platform_path, "platform file (its pointing pitch is replaced)")->required();
  along->add_option("--pitch-deg", o.pitch_deg, "forward and backward look angle")->check(cli::Range(0.01, 60.0));
  along->add_option("--lines", o.lines, "lines of each image")->check(cli::Range(1, 1 << 20));
  along->add_option("--target", o.target, "the point both images centre on")->expected(3);
  auto* passes = app.add_subcommand("orbit-passes", "pushbroom passes of an orbit over --target, each looking sideways by a roll");
  passes->add_option("--sensor", o.sensor_path, "sensor file (pushbroom)")->required();
  passes->add_option("--platform", o.platform_path, "orbit platform file (its over and roll are set per pass)")->required();
  scene.add_frame(*passes, "the scene's frame file (ENU)")->required();
  passes->add_option("--roll-deg", o.rolls, "the passes' across-track look angles")->expected(1, 64);
  passes->add_option("--lines", o.lines, "lines of each image")->check(cli::Range(1, 1 << 20));
  passes->add_option("--target", o.target, "the point every pass centres on")->expected(3);
  auto* block = app.add_subcommand("survey", "nadir frame images along parallel flight lines over --area (or the --mesh's bounds)");
  scene.add_mesh(app, false, "the model: the default target is its bounds' centre; a survey's area its bounds");
  block->add_option("--area", o.area, "ground rectangle x0 y0 x1 y1 (scene frame, z up)")->expected(4);
  block->add_option("--ground", o.block.ground_z, "the ground's z with --area (overlaps hold there)");
  block->add_option("--flying-height", o.block.height, "above the ground (0.1 m to 1000 km)")->check(cli::Range(0.1, 1e6))->required();
  block->add_option("--forward-overlap", o.block.forward_overlap, "along each line (share of the footprint)")->check(cli::Range(0.0, 0.95));
  block->add_option("--side-overlap", o.block.side_overlap, "between lines (share of the footprint)")->check(cli::Range(0.0, 0.95));
  block->add_option("--heading", o.block.heading_deg, "direction of the first line, degrees clockwise from +y");
  auto* path = app.add_subcommand("path", "a camera path through key frames (smooth positions, slerped rotations)");
  path->add_option("--key", o.keys, "a key frame: eye x y z, target x y z (repeatable, at least 2)")->expected(6)
      ->allow_extra_args(false)->take_all()->required();
  path->add_option("--frames", o.frames, "number of frames")->check(cli::Range(2, 1000000));
  app.outputs({"-o"});
  return app.run(argc, argv, [&] {
    std::optional<Bounds> scene_bounds;  // read once: the default target, and a survey's area
    if (!scene.mesh_path.empty()) scene_bounds = mesh::read_mesh(scene.mesh_path).bounds();
    const auto chosen = app.given_subcommands();
    const bool target_given = std::any_of(chosen.begin(), chosen.end(),
                                          [](cli::Command* sub) {
                                            const auto* t = sub->find_option("--target");
                                            return t && t->count() > 0;
                                          });
    if (!target_given && scene_bounds) {
      const Eigen::Vector3d centre = 0.5 * (scene_bounds->first + scene_bounds->second);
      o.target = {centre.x(), centre.y(), centre.z()};
    }
    std::vector<io::View> views;
    if (*along) {
      views = plan::along_track_pair(name, o.sensor_path, read_json_file(o.platform_path), o.platform_path, o.lines,
                                     o.pitch_deg, vec(o.target));
    } else if (*passes) {
      views = plan::orbit_passes(name, o.sensor_path, read_json_file(o.platform_path), o.platform_path, o.lines, o.rolls,
                                 vec(o.target), *scene.read_frame());
    } else {
      const camera::Camera camera = cam.camera(scene);
      if (*one) views.push_back(plan::virtual_view(name, camera, plan::look_at(vec(o.eye), vec(o.target), vec(o.up))));
      else if (*stereo) views = stereo_views(name, camera, o);
      else if (*block) views = survey(name, camera, scene_bounds, o);
      else views = path_views(name, camera, o);
    }
    TextOutput out(output);
    io::write_views(out.stream(), views, output);
    out.commit();
  });
}
