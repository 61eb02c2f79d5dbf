// umbra-eval-shadow: a shadow detector's mask scored against a render's shadow truth (eval/shadow_score.hpp).
#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "eval/error_map.hpp"
#include "eval/shadow_score.hpp"
#include "io/image.hpp"
#include "mesh/mesh.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-eval-shadow",
                   "Scores a shadow detector's mask (any 8-bit image, non-zero = shadow) against a render's shadow truth\n"
                   "(umbra-render --truth shading: NAME.shadow.png; attached and cast shadow both count as shadow): IoU,\n"
                   "precision, recall and F1 over the pixels that see the model, per object with the object layer, and the\n"
                   "share of cast and of attached shadow found. Report on stdout (JSON); optional map of the confusion (PNG:\n"
                   "grey lit, blue shadow found, red false alarm, yellow missed).");
  app.example("umbra-eval-shadow --detected demo-out/relit/relit-shadow-detected.png --truth demo-out/relit/relit.shadow.png \\\n"
              "      --objects demo-out/relit/relit.object.tif --mesh demo-out/mesh.ply --map demo-out/relit/relit-shadow-score.png");
  std::string detected_path, truth_path, objects_path, mesh_path, map_path, report_path;
  app.add_option("--detected", detected_path, "the detector's mask")->required();
  app.add_option("--truth", truth_path, "the render's shadow layer (NAME.shadow.png)")->required();
  app.add_option("--objects", objects_path, "the render's object layer (NAME.object.tif): scores per object");
  app.add_option("--mesh", mesh_path, "the model, to name its objects");
  app.add_option("--map", map_path, "the confusion map (PNG)");
  app.add_option("-o,--output", report_path, "report file (JSON; default stdout)");
  app.outputs({"--map", "-o"});
  return app.run(argc, argv, [&] {
    const Image<std::uint8_t> detected = io::read_image_u8(detected_path);
    const Image<std::uint8_t> truth = io::read_image_u8(truth_path);
    if (detected.width != truth.width || detected.height != truth.height)
      fail(detected_path, "", std::to_string(detected.width) + " x " + std::to_string(detected.height) +
                                  ", the truth is " + std::to_string(truth.width) + " x " + std::to_string(truth.height));
    const Image<std::uint32_t> objects = objects_path.empty() ? Image<std::uint32_t>() : io::read_image_u32(objects_path);
    const std::vector<std::string> names = mesh_path.empty() ? std::vector<std::string>() : mesh::read_mesh(mesh_path).object_names;
    const auto score = eval::score_shadow(detected, truth, objects);
    if (!map_path.empty()) io::write_image(map_path, eval::confusion_colours(score.map));
    nlohmann::json report = score.to_json(names);
    report["detected"] = detected_path;
    if (report_path.empty()) cli::print_line(report);
    else cli::write_report(report_path, report);
  });
}
