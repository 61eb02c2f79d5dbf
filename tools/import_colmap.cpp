// umbra-import-colmap: a COLMAP sparse model -> views file (JSON Lines), with an optional reprojection check.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "io/colmap_model.hpp"
#include "io/reprojection.hpp"
#include "io/views.hpp"

namespace {

nlohmann::json check_report(const umbra::io::ColmapModel& model, bool per_point) {
  const auto report = umbra::io::reproject_model(model);
  nlohmann::json per_image = nlohmann::json::object();
  for (const auto& [id, stats] : report.per_image)
    per_image[model.images.at(id).name] = {{"image_id", id}, {"mean_error_px", stats.mean_error_px}, {"observations", stats.observations}};
  nlohmann::json j = {
      {"model", model.source},
      {"points", report.points},
      {"observations", report.observations},
      {"failed_projections", report.failed_projections},
      {"mean_error_over_points_px", report.mean_over_points_px},
      {"mean_error_over_observations_px", report.mean_over_observations_px},
      {"max_difference_to_colmap_error_px", report.max_difference_px},
      {"max_difference_point3d_id", report.max_difference_point},
      {"per_image", per_image},
  };
  if (per_point) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& p : report.per_point) points.push_back({{"id", p.point3d_id}, {"error_px", p.error_px}, {"colmap_error_px", p.colmap_error_px}});
    j["per_point"] = points;
  }
  return j;
}

}  // namespace

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-import-colmap",
                   "Reads a COLMAP sparse model (binary or text) and writes the views file: one JSON line per registered image.\n"
                   "--check reprojects every point with umbra's own camera models and compares with COLMAP's errors.");
  app.example("umbra-import-colmap demo-out/scene/sparse --images demo-out/scene/images -o demo-out/views.jsonl \\\n"
              "      --check-output demo-out/colmap-check.json");
  app.example("umbra-import-colmap demo-out/scene/sparse --images demo-out/scene/images | jq -r .name");
  std::string model_dir, image_dir, output = "-", format = "auto", check_output;
  bool check = false, per_point = false, allow_missing = false;
  app.add_option("MODEL_DIR", model_dir, "COLMAP model folder (cameras, images, points3D)")->required();
  app.add_option("--images", image_dir, "folder of the photos; each view's image path is IMAGES/NAME (a name that would leave\n"
                                      "the folder, absolute or with '..', is refused)");
  app.add_option("-o,--output", output, "views file to write ('-' for stdout)");
  app.add_option("--format", format, "model form: auto, bin or txt")->check(cli::IsMember({"auto", "bin", "txt"}));
  auto* check_flag = app.add_flag("--check", check, "reproject every point with umbra's cameras and print the errors as JSON");
  app.add_option("--check-output", check_output, "write the check's JSON here instead of stderr (implies --check)");
  app.add_flag("--per-point", per_point, "include every point's error in the check")->needs(check_flag);
  app.add_flag("--allow-missing-images", allow_missing, "do not fail when an image file is absent from --images");

  app.outputs({"-o", "--check-output"});
  app.input_folder("MODEL_DIR");
  return app.run(argc, argv, [&] {
    using umbra::io::ColmapFormat;
    const umbra::io::ColmapModel model =
        format == "auto" ? umbra::io::read_colmap_model(model_dir)
                         : umbra::io::read_colmap_model(model_dir, format == "bin" ? ColmapFormat::Binary : ColmapFormat::Text);
    const auto views = umbra::io::views_from_colmap(model, image_dir);
    if (!image_dir.empty() && !allow_missing)
      for (const auto& v : views) {
        if (!std::filesystem::is_regular_file(v.image))
          umbra::fail(v.image, "", "image '" + v.name + "' of the model is missing from " + image_dir);
        if (std::filesystem::file_size(v.image) == 0)
          umbra::fail(v.image, "", "image '" + v.name + "' of the model is an empty file");
      }
    nlohmann::json report;
    if (check || !check_output.empty()) report = check_report(model, per_point);

    umbra::TextOutput out(output);
    umbra::io::write_views(out.stream(), views, output);
    out.commit();
    if (!report.is_null()) {
      umbra::TextOutput check_out(check_output.empty() ? "" : check_output);
      if (check_output.empty() && (output.empty() || output == "-")) {
        std::cerr << report.dump(2) << '\n';  // stdout carries the views
      } else {
        check_out.stream() << report.dump(2) << '\n';
        check_out.commit();
      }
    }
    umbra::summary("wrote " + std::to_string(views.size()) + " views");
  });
}
