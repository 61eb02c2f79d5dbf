// umbra-register: the correction that best aligns a model with its images (register/multi_view.hpp).
#include "common/edge_options.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/image.hpp"
#include "register/multi_view.hpp"

#include <map>

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-register",
                   "Registers a model with its images: per view the image shift that best matches the model to the image\n"
                   "(its predicted shading under the known sun correlated with the image, or its boundaries on the image's\n"
                   "edges), then the one 3D translation of the model that explains those shifts best (weighted least squares\n"
                   "over the views), with per-view disagreement and edge residuals before and after. A shift or translation\n"
                   "is applied only where it is well determined and the model, seen through the result, matches its photo\n"
                   "at least as well as with the cameras as given (the report says which and why; --force overrides).");
  app.example("umbra-register --views demo-out/views.jsonl --mesh demo-out/mesh.ply --radius 5 \\\n"
              "      -o demo-out/registered.jsonl --report demo-out/registration.json");
  app.example("umbra-register --views demo-out/giza-views.jsonl --mesh demo-out/pyramid.ply \\\n"
              "      --frame demo-out/pyramid-frame.json --radius 40 -o demo-out/giza-registered.jsonl \\\n"
              "      --mesh-out demo-out/giza-pyramid-registered.ply --report demo-out/giza-registration.json");
  cli::SceneOptions scene;
  registration::MultiViewOptions options;
  std::string output = "-", mesh_out, report_path;
  scene.add_views(app);
  scene.add_mesh(app);
  scene.add_frame(app);
  app.add_option("--radius", options.radius, "largest shift tried, pixels")->check(cli::Range(1, 200));
  cli::EdgeOptions edges;
  edges.add(app);
  std::string search = "auto";
  app.add_option("--search", search,
                 "what a view's shift is searched by: shading (the gradient of the predicted shading under the sun\n"
                 "correlated with the photo's), edges (the model's edges against the photo's gradient), or auto\n"
                 "(shading where the sun is known, else edges)")
      ->check(cli::IsMember({"auto", "shading", "edges"}));
  app.add_flag("--force", options.force,
               "apply every shift and the translation even where refused: poorly determined (a weak peak, a shift on\n"
               "the window's edge), or the model matching its photo worse than with the cameras as given");
  app.add_option("--crease-deg", options.crease_deg, "geometric edges: faces meeting at a larger angle make a crease")
      ->check(cli::Range(0.0, 180.0));
  app.add_option("--weak-peak", options.weak_peak_ratio,
                 "a best score less than this many times any shift 3 px away is weak evidence (a warning)")
      ->check(cli::Range(1.0, 10.0));
  std::string bias_prior = "when-weak";
  app.add_option("--bias-prior", bias_prior,
                 "hold the translation's horizontal part to the RPCs' stated bias (ERR_BIAS, or --bias-sigma):\n"
                 "when-weak (when the absolute shift is poorly determined), always or never")
      ->check(cli::IsMember({"when-weak", "always", "never"}));
  app.add_option("--bias-sigma", options.bias_sigma_m, "the prior's sigma per horizontal axis (frame units), for views\n"
                 "whose RPCs state none")
      ->check(cli::PositiveNumber);
  app.add_flag("--full-renders", options.full_renders,
               "cast every pixel of the residual renders (they otherwise cast only the band where the model's\n"
               "edges can be, for the same report): a check, slower");
  app.add_option("-o,--output", output, "views with each RPC view's image shift set ('-' for stdout)");
  app.add_option("--mesh-out", mesh_out, "the model moved by the common translation");
  app.add_option("--report", report_path, "registration report (JSON; default stderr)");
  app.outputs({"-o", "--mesh-out", "--report"});
  return app.run(argc, argv, [&] {
    options.edges = edges.model();
    options.bias_prior = bias_prior == "always"  ? registration::BiasPrior::Always
                         : bias_prior == "never" ? registration::BiasPrior::Never
                                                 : registration::BiasPrior::WhenWeak;
    options.toward_sun = edges.toward_sun();
    options.search = search == "edges"         ? registration::SearchScore::Edges
                     : search == "shading" ? registration::SearchScore::Shading
                                               : registration::SearchScore::Auto;
    const auto views = scene.read_views();
    std::vector<Image<float>> photos;
    for (const auto& view : views) {
      if (view.image.empty()) fail(scene.views_path, view.name, "the view has no image to register with");
      photos.push_back(io::to_gray(io::read_image_float(view.image)));
    }
    const auto result = registration::register_views(views, photos, mesh::read_mesh(scene.mesh_path), scene.read_frame(), options);
    TextOutput out(output);
    io::write_views(out.stream(), result.views, output);
    if (!mesh_out.empty()) mesh::write_ply(mesh_out, result.moved);
    out.commit();
    cli::write_report(report_path, result.report.json());
  });
}
