// umbra-eval-light: a relit view or a pseudo-albedo scored against a reference of known light
// (eval/light_score.hpp), by class of pixel.
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "eval/light_score.hpp"
#include "io/image.hpp"
#include "io/views.hpp"
#include "sensor/view_sensor.hpp"
#include "synth/selection.hpp"

using namespace umbra;

namespace {

// One view's files (the optional ones empty when not given).
struct ViewFiles {
  std::string image, reference, mask, albedo_layer, reference_albedo;
};

std::string at(const std::vector<std::string>& paths, std::size_t k) { return paths.empty() ? "" : paths[k]; }

// The view's scores by class (eval/light_score.hpp), and the error split where the albedo layers are given.
nlohmann::json score_view(const raycast::Scene& model, const io::View& view, const std::optional<geo::Frame>& frame,
                          const cli::SceneOptions& scene, const std::string& old_sun_path, const ViewFiles& files,
                          int edge_radius, double peak) {
  const Image<float> image = io::read_image_float(files.image);
  const Image<float> reference = io::read_image_float(files.reference);
  const auto sensor = sensor::make_sensor(view, frame);
  std::optional<Eigen::Vector3d> old_sun;
  if (!old_sun_path.empty()) {
    cli::SceneOptions old = scene;
    old.sun_path = old_sun_path;
    old.toward_sun.clear();
    old_sun = old.toward_sun_for(view, frame);
  }
  auto classes = eval::view_classes(model, *sensor, scene.toward_sun_for(view, frame), old_sun);
  if (!files.mask.empty()) {
    // The render's MaskBit layer: default-filled or without information (synth/selection.hpp).
    classes.unmapped = io::read_image_u8(files.mask);
    for (auto& m : classes.unmapped.pixels) m = (m & (synth::kDefaultFilled | synth::kNoInformation)) != 0;
  }
  nlohmann::json report = old_sun ? eval::score_relight(image, reference, classes, edge_radius, peak).to_json()
                                  : eval::score_albedo(image, reference, classes, edge_radius).to_json();
  if (!files.albedo_layer.empty()) {
    const auto parts = eval::split_relight(image, io::read_image_float(files.albedo_layer), reference,
                                           io::read_image_float(files.reference_albedo));
    report["light_only"] = eval::score_relight(parts.light_only, reference, classes, edge_radius, peak).to_json();
    report["albedo_only"] = eval::score_relight(parts.albedo_only, reference, classes, edge_radius, peak).to_json();
  }
  return report;
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-eval-light",
                   "Scores a relit view (umbra-render --light) or a pseudo-albedo (umbra-albedo) against a reference of\n"
                   "known light: a path tracer's render of the same camera and sun, or its albedo pass. Errors (RMSE, PSNR\n"
                   "against --peak, and as 8-bit sRGB; MAE, median ratio per channel) by class of pixel: sunlit or in shade under the\n"
                   "image's sun and, for a relit view, under the sources' sun (--source-sun), so that surfaces that were in\n"
                   "shadow in the sources are scored apart. Pixels next to a change of surface or shadow are left out.\n"
                   "Report on stdout (JSON).");
  app.example("umbra-eval-light --views demo-out/light/scene/novel.jsonl --view new-n --mesh demo-out/light/scene/mesh.obj \\\n"
              "      --sun demo-out/light/scene/sun30.sun.json --source-sun demo-out/light/scene/sun60.sun.json \\\n"
              "      --image demo-out/light/bounces4/sun60/new-n.sun30.exr --mask demo-out/light/bounces4/sun60/new-n.sun30.mask.png \\\n"
              "      --reference tests/data/light-reference/new-n.sun30.exr \\\n"
              "      --albedo-layer demo-out/light/bounces4/sun60/new-n.sun30.albedo.tif --reference-albedo tests/data/light-reference/new-n.albedo.exr");
  app.example("umbra-eval-light --views demo-out/light/scene/sources.sun60.jsonl --mesh demo-out/light/scene/mesh.obj \\\n"
              "      --sun demo-out/light/scene/sun60.sun.json --view src-ne --view src-top \\\n"
              "      --image demo-out/light/bounces4/sun60/albedo/src-ne.albedo.tif --reference tests/data/light-reference/src-ne.albedo.exr \\\n"
              "      --image demo-out/light/bounces4/sun60/albedo/src-top.albedo.tif --reference tests/data/light-reference/src-top.albedo.exr");
  cli::SceneOptions scene;
  std::vector<std::string> image_paths, reference_paths, mask_paths, albedo_layer_paths, reference_albedo_paths;
  std::string old_sun_path, report_path;
  int edge_radius = 1;
  double peak = 1;
  scene.add_views(app, true, "views file holding the scored views' cameras");
  scene.add_view(app, true, "a scored view (default: the file's only one); several: one --image, --reference (and --mask,\n"
                 "--albedo-layer, --reference-albedo where given) each, in the same order, and a JSON line each");
  scene.add_mesh(app);
  scene.add_frame(app);
  scene.add_sun(app, "the images'");
  app.add_option("--image", image_paths, "the relit view or the pseudo-albedo (linear values)")->required();
  app.add_option("--reference", reference_paths, "the reference render or albedo pass (linear values)")->required();
  auto* old_sun_opt = app.add_option("--source-sun", old_sun_path, "a relit view: the sun file of the sources (omit for a pseudo-albedo)");
  app.add_option("--mask", mask_paths, "a relit view: the render's mask layer (NAME.mask.png); pixels no source sees are left out")
      ->needs(old_sun_opt);
  auto* albedo_layer = app.add_option("--albedo-layer", albedo_layer_paths,
                                      "a relit view: the render's albedo layer (NAME.albedo.tif), to split the error between\n"
                                      "the light and the albedo (needs --reference-albedo)")->needs(old_sun_opt);
  auto* reference_albedo = app.add_option("--reference-albedo", reference_albedo_paths,
                                          "a relit view: the reference's albedo pass of the same camera")->needs(albedo_layer);
  albedo_layer->needs(reference_albedo);
  app.add_option("--edge-radius", edge_radius, "pixels left out around surface and shadow changes")->check(cli::Range(0, 16));
  app.add_option("--peak", peak, "a relit view: the value of a white sunlit surface in the images, the PSNRs' peak (and\n"
                 "255 in their 8-bit sRGB encoding, psnr_srgb8_db)")->check(cli::PositiveNumber);
  app.add_option("-o,--output", report_path, "report file (JSON; default stdout); one view only");
  app.outputs({"-o"});
  return app.run(argc, argv, [&] {
    const std::size_t n = std::max<std::size_t>(1, scene.view_names.size());
    auto one_each = [&](const std::vector<std::string>& paths, const std::string& option, bool optional) {
      if (!(paths.size() == n || (optional && paths.empty())))
        throw UsageError(option + ": give one for each --view (" + std::to_string(n) + "), got " + std::to_string(paths.size()));
    };
    one_each(image_paths, "--image", false);
    one_each(reference_paths, "--reference", false);
    one_each(mask_paths, "--mask", true);
    one_each(albedo_layer_paths, "--albedo-layer", true);
    one_each(reference_albedo_paths, "--reference-albedo", true);
    if (n > 1 && !report_path.empty()) throw UsageError("-o takes one view's report; several views print a JSON line each");
    const auto frame = scene.read_frame();
    const auto views = io::read_views(scene.views_path);
    const auto loaded = scene.read_mesh();
    for (std::size_t k = 0; k < n; ++k) {
      const io::View& view = io::pick_view(views, scene.views_path, scene.view_names.empty() ? "" : scene.view_names[k], "--view");
      nlohmann::json report = score_view(*loaded->scene, view, frame, scene, old_sun_path,
                                         {image_paths[k], reference_paths[k], at(mask_paths, k), at(albedo_layer_paths, k),
                                          at(reference_albedo_paths, k)},
                                         edge_radius, peak);
      report["view"] = view.name;
      report["image"] = image_paths[k];
      report["reference"] = reference_paths[k];
      if (report_path.empty()) cli::print_line(report);
      else cli::write_report(report_path, report);
    }
  });
}
