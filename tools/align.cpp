// umbra-align: moves a COLMAP model onto a mesh made elsewhere (register/model_to_mesh.hpp) and writes the
// aligned views (and optionally the aligned model).
#include <filesystem>

#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "register/model_to_mesh.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-align",
                   "Fits a COLMAP model's 3D points to a mesh (robust point-to-plane, similarity or rigid) and writes the\n"
                   "views of the moved cameras. Use it when the mesh comes from another pipeline (MVS, LiDAR, a GIS) and\n"
                   "the model was only roughly put in its frame. The report (JSON) gives the motion, the point-to-surface\n"
                   "distances and the keypoint transfer through the mesh before and after.");
  app.example("umbra-align demo-out/scene/sparse --mesh demo-out/mesh.ply --images demo-out/scene/images \\\n"
              "      -o demo-out/aligned.jsonl --report demo-out/align.json");
  app.example("umbra-align demo-out/scene/sparse --mesh demo-out/mesh.ply --images demo-out/scene/images \\\n"
              "      -o demo-out/adjusted.jsonl --report demo-out/adjust.json --adjust --intrinsics fx,fy,cx,cy");
  app.example("umbra-align demo-out/scene/sparse --mesh demo-out/mesh.ply --check-only");
  std::string model_dir, image_dir, output = "-", report_path, model_out;
  bool rigid = false, check_only = false;
  registration::ModelToMeshOptions options;
  cli::SceneOptions scene;
  app.add_option("MODEL_DIR", model_dir, "COLMAP model folder (binary or text)")->required();
  scene.add_mesh(app, true, "the mesh to align to");
  app.add_option("--images", image_dir, "folder of the photos; each view's image path is IMAGES/NAME");
  auto* out_option = app.add_option("-o,--output", output, "aligned views file ('-' for stdout)");
  app.add_option("--report", report_path, "write the report here (default: stderr; stdout with --check-only)");
  auto* model_out_option = app.add_option("--model-out", model_out, "also write the aligned model, COLMAP text form, into this folder");
  app.add_flag("--rigid", rigid, "fit a rigid motion (keep the model's scale)");
  auto* check = app.add_flag("--check-only", check_only, "only report how well model and mesh agree; move nothing, write no views");
  check->excludes(out_option)->excludes(model_out_option);
  app.add_option("--max-iterations", options.alignment.max_iterations, "bound on the re-weighted iterations")->check(cli::Range(1, 1000));
  auto* adjust = app.add_flag("--adjust", options.adjust,
                              "after the motion, bundle-adjust intrinsics, poses and points with the points held to the\n"
                              "mesh, so that the mesh projects where the photos show it (a mesh made with another calibration)");
  adjust->excludes(check);
  app.add_option("--intrinsics", options.bundle.intrinsics,
                 "with --adjust: the camera parameters to refine, by the model's names (fx,fy,cx,cy,k1,...), 'all'\n"
                 "or 'none'")
      ->delimiter(',')->needs(adjust);
  app.add_option("--max-rounds", options.bundle.max_rounds, "with --adjust: bound on the association rounds")
      ->check(cli::Range(1, 100))->needs(adjust);
  app.outputs({"-o", "--report"});
  app.output_folders({"--model-out"});
  app.input_folder("MODEL_DIR");
  return app.run(argc, argv, [&] {
    options.alignment.similarity = !rigid;
    if (options.bundle.intrinsics == std::vector<std::string>{"none"}) options.bundle.intrinsics.clear();
    if (!model_out.empty() && std::filesystem::exists(model_out) && std::filesystem::equivalent(model_out, model_dir))
      fail(model_out, "", "--model-out must not be the input model's folder");
    const io::ColmapModel model = io::read_colmap_model(model_dir);
    const auto mesh = scene.read_mesh();
    if (check_only) {
      TextOutput report_out(report_path.empty() ? "-" : report_path);
      report_out.stream() << nlohmann::json{{"keypoint_transfer", registration::keypoint_transfer_report(*mesh->scene, model)}}.dump(2)
                          << '\n';
      report_out.commit();
      return;
    }
    const auto result = registration::align_model_to_mesh(model, *mesh->scene, options);
    TextOutput out(output);
    io::write_views(out.stream(), io::views_from_colmap(result.model, image_dir), output);
    if (!model_out.empty()) {
      create_folders(model_out);
      io::write_colmap_text(result.model, model_out);
    }
    out.commit();
    cli::write_report(report_path, result.report);
  });
}
