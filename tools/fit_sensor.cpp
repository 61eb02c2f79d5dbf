// umbra-fit-sensor: a real view's camera as a sensor file on a platform, written as a views line umbra-render
// takes: a physical pushbroom fitted to an RPC (calibration/pushbroom_fit.hpp), or a central camera as an area
// detector with its lens as a grid (calibration/frame_sensor.hpp).
#include "calibration/frame_sensor.hpp"
#include "calibration/pushbroom_fit.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "sensor/view_sensor.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-fit-sensor",
                   "Writes a view's camera as a sensor on a platform (a views line, camera model SENSOR, sensor and platform\n"
                   "inline) that can then be varied. An RPC camera gets a physical pushbroom fitted to it: a line of detectors\n"
                   "behind a lens on a circular orbit of the given altitude and inclination, with its pointing, focal length, line\n"
                   "period and start time; the report gives ray residuals, then exact projections of a check grid against the\n"
                   "camera's pixels. A central camera (COLMAP) becomes an area detector whose lens field is a grid sampled from\n"
                   "the camera's rays, on a platform standing where the camera is; the report gives the grid's error.");
  app.example("umbra-fit-sensor --views demo-out/giza-registered.jsonl --view img2.tif --frame demo-out/pyramid-frame.json \\\n"
              "      --heights 40 250 -o demo-out/giza-img2-physical.jsonl --report demo-out/giza-img2-physical.json");
  app.example("umbra-fit-sensor --views demo-out/views.jsonl --view view1.png -o demo-out/view1-sensor.jsonl "
              "--report demo-out/view1-sensor.json");
  cli::SceneOptions scene;
  calibration::PushbroomFitOptions options;
  std::string output, report_path, name;
  std::vector<double> heights;
  scene.add_views(app);
  scene.add_view(app, false, "the view to fit")->required();
  scene.add_frame(app, "the scene's frame file (ENU; RPC cameras)");
  app.add_option("--heights", heights, "RPC cameras: lowest and highest ellipsoidal height of the scene (m)")->expected(2);
  app.add_option("--altitude", options.altitude_m, "the orbit's altitude (m): an RPC over a small scene tells it only weakly")
      ->check(cli::Range(1e5, 1e8));
  app.add_option("--inclination", options.inclination_deg, "the orbit's inclination (degrees)")->check(cli::Range(0.01, 179.99));
  app.add_option("--pitch-um", options.pitch_um, "detector pitch (µm); only focal length / pitch is measured")->check(cli::PositiveNumber);
  app.add_option("--grid", options.grid, "RPC cameras: fitting points per side of the image")->check(cli::Range(4, 100));
  double frame_pitch_um = 5;
  int nodes = 41;
  app.add_option("--frame-pitch-um", frame_pitch_um, "central cameras: detector pitch (µm)")->check(cli::PositiveNumber);
  app.add_option("--nodes", nodes, "central cameras: lens grid nodes across the detector")->check(cli::Range(4, 1000));
  app.add_option("--name", name, "name of the fitted view (default: the view's name with -sensor)");
  app.add_option("-o,--output", output, "views file of the fitted sensor")->required();
  app.add_option("--report", report_path, "the fit's report (JSON); default stdout");
  app.outputs({"-o", "--report"});
  return app.run(argc, argv, [&] {
    const io::View view = scene.read_view();
    const std::string fitted_name = name.empty() ? view.name + "-sensor" : name;
    nlohmann::json report;
    io::View fitted;
    if (view.camera) {
      const auto fit = calibration::frame_sensor_from_camera(*view.camera, view.cam_from_world, frame_pitch_um, nodes);
      fitted = fit.view(fitted_name, "");
      report = fit.report();
    } else {
      if (heights.size() != 2 || !(heights[1] > heights[0]))
        throw UsageError("an RPC camera needs --heights LOW HIGH (the scene's ellipsoidal heights, low < high)");
      const auto frame = scene.read_frame();
      if (!frame) throw UsageError("an RPC camera needs the scene's frame (--frame)");
      options.min_height_m = heights[0];
      options.max_height_m = heights[1];
      const auto target = sensor::make_sensor(view, frame);
      const auto fit = calibration::fit_pushbroom(*target, *frame, options);
      fitted = fit.view(fitted_name, "");
      report = fit.report();
      if (fit.check_max_px > 1) log("warning: the fitted sensor is off by up to " + std::to_string(fit.check_max_px) + " px");
      if (!fit.converged) log("warning: the fit did not converge: " + fit.termination);
    }
    TextOutput out(output);
    io::write_views(out.stream(), {fitted}, output);
    out.commit();
    report["view"] = view.name;
    cli::write_report(report_path, report);
  });
}
