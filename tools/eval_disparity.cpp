// umbra-eval-disparity: a stereo algorithm's disparity map scored against the pair truth umbra-render --pair
// wrote (eval/disparity_score.hpp).
#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "eval/disparity_score.hpp"
#include "eval/error_map.hpp"
#include "io/image.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-eval-disparity",
                   "Scores a disparity map (float TIFF, NaN or non-finite where unmatched; left x matches right x - d) against\n"
                   "the truth of the pair (umbra-render --pair: NAME.disparity.tif, NAME.pair-visibility.png): end-point error\n"
                   "and bad-pixel rates, where both views see the point and where the right view cannot (occluded). Report\n"
                   "on stdout (JSON); optional error map (|error|, float TIFF) and its preview (PNG: black to yellow at\n"
                   "--full-scale, magenta where a disparity was expected and is missing).");
  app.example("umbra-eval-disparity --estimate demo-out/pair-sgbm.tif --truth demo-out/pair-left.disparity.tif \\\n"
              "      --visibility demo-out/pair-left.pair-visibility.png --preview demo-out/pair-sgbm-error.png");
  std::string estimate_path, truth_path, visibility_path, error_path, preview_path, report_path;
  std::vector<double> thresholds{1, 2, 3};
  double full_scale = 4;
  app.add_option("--estimate", estimate_path, "the algorithm's disparity map")->required();
  app.add_option("--truth", truth_path, "the truth's disparity layer (NAME.disparity.tif)")->required();
  app.add_option("--visibility", visibility_path, "the truth's visibility layer (NAME.pair-visibility.png)")->required();
  app.add_option("--thresholds", thresholds, "bad-pixel thresholds (px)")->check(cli::PositiveNumber);
  app.add_option("--error-map", error_path, "|estimate - truth| (float TIFF, NaN where either is missing)");
  app.add_option("--preview", preview_path, "the error map to look at (PNG)");
  app.add_option("--full-scale", full_scale, "preview: error shown at full colour (px)")->check(cli::PositiveNumber);
  app.add_option("-o,--output", report_path, "report file (JSON; default stdout)");
  app.outputs({"--error-map", "--preview", "-o"});
  return app.run(argc, argv, [&] {
    const Image<float> estimate = io::read_image_float(estimate_path);
    const Image<float> truth = io::read_image_float(truth_path);
    const Image<std::uint8_t> visibility = io::read_image_u8(visibility_path);
    if (estimate.channels != 1) fail(estimate_path, "", "expected one channel (a disparity map), found " + std::to_string(estimate.channels));
    if (estimate.width != truth.width || estimate.height != truth.height)
      fail(estimate_path, "", std::to_string(estimate.width) + " x " + std::to_string(estimate.height) +
                                  ", the truth is " + std::to_string(truth.width) + " x " + std::to_string(truth.height));
    const auto score = eval::score_disparity(estimate, truth, visibility, thresholds);
    if (!error_path.empty()) io::write_image(error_path, score.error);
    if (!preview_path.empty())
      io::write_image(preview_path, eval::error_colours(score.error, [&](int x, int y) {
        const auto v = visibility.at(x, y);
        return (v == 1 || v == 2) && std::isfinite(truth.at(x, y));
      }, full_scale, false));
    nlohmann::json report = score.to_json();
    report["estimate"] = estimate_path;
    report["truth"] = truth_path;
    if (report_path.empty()) cli::print_line(report);
    else cli::write_report(report_path, report);
  });
}
