// umbra-plan: virtual views for acquisitions nobody has made: a camera placed by where it is and what it looks at,
// a stereo pair by base-to-height ratio, a camera path through key frames (plan/acquisition.hpp). Writes a views
// file that umbra-render and umbra-itembuf take with --new.
#include "common/camera_options.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/json_reader.hpp"
#include "plan/acquisition.hpp"

using namespace umbra;

namespace {

Eigen::Vector3d vec(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-plan",
                   "Writes virtual views (a views file) for acquisitions: a camera at --eye looking at --target, a stereo pair\n"
                   "by base-to-height ratio (converged on the target, or parallel and rectified), or a camera path through key\n"
                   "frames for a sequence. Cameras are SIMPLE_PINHOLE from --width --height --focal, another COLMAP model with\n"
                   "--model --params, or the intrinsics of a real view (--like with --views).");
  app.example("umbra-plan look-at --eye 12 -20 14 --target 0 0 2 --width 640 --height 480 --focal 600 -o demo-out/plan-one.jsonl");
  app.example("umbra-plan stereo --target 0 0 0 --distance 40 --base-to-height 0.25 --rectified --width 640 --height 480 \\\n"
              "      --focal 700 -o demo-out/plan-pair.jsonl");
  app.example("umbra-plan stereo --target 0 0 0 --distance 3000 --base-to-height 0.3 --rectified --centred --width 800 \\\n"
              "      --height 800 --focal 3000 --name giza -o demo-out/giza-pair.jsonl");
  app.example("umbra-plan along-track --sensor samples/sensors/line-scanner.json --platform samples/sensors/flight-over-sample.json \\\n"
              "      --pitch-deg 15 --lines 800 -o demo-out/plan-along.jsonl");
  app.example("umbra-plan path --key 30 -30 25 0 0 0 --key 30 30 20 0 0 2 --key -30 30 25 0 0 0 --frames 60 \\\n"
              "      --views demo-out/views.jsonl --like view1.png -o demo-out/plan-path.jsonl");
  cli::SceneOptions scene;
  cli::CameraOptions cam;
  std::string output = "-", name = "plan";
  std::vector<double> up{0, 0, 1};
  scene.add_views(app, false, "views file of the real views (for --like)");
  cam.add(app);
  app.add_option("--up", up, "the scene's up")->expected(3);
  app.add_option("--name", name, "name of the view (pairs: NAME-left, NAME-right; paths: NAME-0000 ...)");
  app.add_option("-o,--output", output, "views file ('-': stdout)");
  app.require_subcommand(1);
  app.fallthrough();  // the camera and output options may follow the subcommand
  std::vector<double> eye, target{0, 0, 0}, base{1, 0, 0}, keys;
  double distance = 100, ratio = 0.3;
  bool rectified = false, centred = false;
  int frames = 60;
  auto* one = app.add_subcommand("look-at", "one camera at --eye looking at --target");
  one->add_option("--eye", eye, "camera centre")->expected(3)->required();
  one->add_option("--target", target, "the point it looks at")->expected(3);
  auto* stereo = app.add_subcommand("stereo", "a pair above --target at --distance, base = ratio x distance");
  stereo->add_option("--target", target, "the point both look at")->expected(3);
  stereo->add_option("--distance", distance, "from the base's middle to the target, along up")->check(CLI::PositiveNumber);
  stereo->add_option("--base-to-height", ratio, "base-to-height ratio")->check(CLI::PositiveNumber);
  stereo->add_option("--base-direction", base, "direction of the base (made horizontal)")->expected(3);
  stereo->add_flag("--rectified", rectified, "parallel optical axes looking down (disparity = column difference)");
  stereo->add_flag("--centred", centred, "rectified: principal points shifted so the target is at both images' centre")
      ->needs("--rectified");
  std::string sensor_path, platform_path;
  double pitch_deg = 10;
  int lines = 1000;
  auto* along = app.add_subcommand("along-track", "a pushbroom stereo pair: one pass looking forward, then backward");
  along->add_option("--sensor", sensor_path, "sensor file (pushbroom)")->required();
  along->add_option("--platform", platform_path, "platform file (its pointing pitch is replaced)")->required();
  along->add_option("--pitch-deg", pitch_deg, "forward and backward look angle")->check(CLI::Range(0.01, 60.0));
  along->add_option("--lines", lines, "lines of each image")->check(CLI::Range(1, 1 << 20));
  along->add_option("--target", target, "the point both images centre on")->expected(3);
  auto* path = app.add_subcommand("path", "a camera path through key frames (smooth positions, slerped rotations)");
  path->add_option("--key", keys, "a key frame: eye x y z, target x y z (repeatable, at least 2)")->expected(6)
      ->allow_extra_args(false)->take_all()->required();
  path->add_option("--frames", frames, "number of frames")->check(CLI::Range(2, 1000000));
  return app.run(argc, argv, [&] {
    std::vector<io::View> views;
    if (*along) {
      views = plan::along_track_pair(name, sensor_path, read_json_file(platform_path), platform_path, lines, pitch_deg,
                                     vec(target));
      TextOutput out(output);
      io::write_views(out.stream(), views);
      out.commit();
      return;
    }
    const camera::Camera camera = cam.camera(scene);
    if (*one) {
      views.push_back(plan::virtual_view(name, camera, plan::look_at(vec(eye), vec(target), vec(up))));
    } else if (*stereo) {
      plan::StereoPair p;
      p.target = vec(target);
      p.up = vec(up);
      p.base_direction = vec(base);
      p.distance = distance;
      p.base_to_height = ratio;
      p.converged = !rectified;
      p.centred = centred;
      views = plan::stereo_pair(name, camera, p);
    } else {
      if (keys.size() < 12 || keys.size() % 6 != 0) throw UsageError("--key: at least two key frames of 6 numbers each");
      std::vector<plan::KeyFrame> frames_in;
      for (std::size_t k = 0; k < keys.size(); k += 6)
        frames_in.push_back({{keys[k], keys[k + 1], keys[k + 2]}, {keys[k + 3], keys[k + 4], keys[k + 5]}});
      views = plan::camera_path(name, camera, frames_in, vec(up), frames);
    }
    TextOutput out(output);
    io::write_views(out.stream(), views);
    out.commit();
  });
}
