// umbra-fit-sensor: a physical pushbroom sensor (a detector line on an orbit) fitted to a real view's camera,
// written as a views line umbra-render takes (calibration/pushbroom_fit.hpp).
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
                   "Fits a physical pushbroom sensor to a view's camera (an RPC): a line of detectors behind a lens on a circular\n"
                   "orbit of the given altitude and inclination, with its pointing, focal length, line period and start time. It\n"
                   "writes the fitted sensor as a views line (camera model SENSOR, sensor and platform inline) and reports the fit:\n"
                   "ray residuals, then exact projections of a check grid against the camera's own pixels.");
  app.example("umbra-fit-sensor --views demo-out/giza-registered.jsonl --view img2.tif --frame demo-out/pyramid-frame.json \\\n"
              "      --heights 40 250 -o demo-out/giza-img2-physical.jsonl --report demo-out/giza-img2-physical.json");
  cli::SceneOptions scene;
  calibration::PushbroomFitOptions options;
  std::string output, report_path, name;
  std::vector<double> heights;
  scene.add_views(app);
  scene.add_view(app, false, "the view to fit")->required();
  scene.add_frame(app, "the scene's frame file (ENU)")->required();
  app.add_option("--heights", heights, "lowest and highest ellipsoidal height of the scene (m)")->expected(2)->required();
  app.add_option("--altitude", options.altitude_m, "the orbit's altitude (m): an RPC over a small scene tells it only weakly")
      ->check(CLI::Range(1e5, 1e8));
  app.add_option("--inclination", options.inclination_deg, "the orbit's inclination (degrees)")->check(CLI::Range(0.01, 179.99));
  app.add_option("--pitch-um", options.pitch_um, "detector pitch (µm); only focal length / pitch is measured")->check(CLI::PositiveNumber);
  app.add_option("--grid", options.grid, "fitting points per side of the image")->check(CLI::Range(4, 100));
  app.add_option("--name", name, "name of the fitted view (default: the view's name with -physical)");
  app.add_option("-o,--output", output, "views file of the fitted sensor")->required();
  app.add_option("--report", report_path, "the fit's report (JSON); default stdout");
  return app.run(argc, argv, [&] {
    if (!(heights[1] > heights[0])) throw UsageError("--heights: the highest must lie above the lowest");
    options.min_height_m = heights[0];
    options.max_height_m = heights[1];
    const io::View view = scene.read_view();
    const auto frame = scene.read_frame();
    const auto target = sensor::make_sensor(view, frame);
    const auto fit = calibration::fit_pushbroom(*target, *frame, options);
    TextOutput out(output);
    io::write_views(out.stream(), {fit.view(name.empty() ? view.name + "-physical" : name, "")});
    out.commit();
    nlohmann::json report = fit.report();
    report["view"] = view.name;
    if (fit.check_max_px > 1) log("warning: the fitted sensor is off by up to " + std::to_string(fit.check_max_px) + " px");
    if (!fit.converged) log("warning: the fit did not converge: " + fit.termination);
    cli::write_report(report_path, report);
  });
}
