// umbra-fit-light: the lighting coefficients a, b (sunlit) and u, v (shady) of a real image.
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "io/views.hpp"
#include "light/light.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"
#include "io/image.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-fit-light",
                   "Fits the paper's lighting coefficients per channel and writes the light file (JSON): a = I_shadow / I_sun\n"
                   "and b = (1 - a) / cos(theta1) from sunlit/shady pairs of horizontal surfaces, u and v of the shady model\n"
                   "I_shadow = u + v·A from pairs of different albedo. Pairs come from the image's item and shadow buffers\n"
                   "(per near-horizontal face: its shady pixels and its sunlit pixels next to them, away from shadow edges), or\n"
                   "from regions you give (--sunlit/--shady, one pair each; two pairs of different albedo also fit u and v).");
  app.example("umbra-fit-light --views demo-out/views.jsonl --view view2.png --mesh demo-out/mesh.ply \\\n"
              "      --sun demo-out/scene/sun.json --block 12 --min-pixels 8 --gap 2 -o demo-out/light.json");
  std::string encoding = "auto";
  std::string output = "-";
  cli::SceneOptions scene;
  std::vector<std::string> sunlit, shady;
  light::FitOptions options;
  scene.add_views(app);
  app.add_option("--encoding", encoding, "image values: auto (8-bit files are sRGB), srgb or linear")
      ->check(cli::IsMember({"auto", "srgb", "linear"}));
  scene.add_view(app, false, "the view to fit")->required();
  scene.add_mesh(app);
  scene.add_sun(app);
  scene.add_frame(app, "the scene's frame file (the sun comes from the view's time there)");
  auto* sunlit_opt = app.add_option("--sunlit", sunlit, "sunlit region x0,y0,x1,y1 (pixels); repeat for a second pair");
  auto* shady_opt = app.add_option("--shady", shady, "shady region of the same surface, x0,y0,x1,y1; one per --sunlit");
  sunlit_opt->needs(shady_opt);
  shady_opt->needs(sunlit_opt);
  app.add_option("--saturation", options.saturation, "image values at or above this are left out");
  app.add_option("--block", options.block, "one pair per face and image block of this size (textured surfaces); 0: per face")
      ->check(cli::Range(0, 1024));
  app.add_option("--min-pixels", options.min_pixels, "sunlit and shady pixels a pair needs, each")->check(cli::Range(1, 1000000));
  app.add_option("--band", options.band, "sunlit pixels within this many pixels of the shade pair with it")->check(cli::Range(2, 500));
  app.add_option("--gap", options.boundary_gap, "pixels left out either side of shadow edges")->check(cli::Range(0, 32));
  app.add_option("-o,--output", output, "light file ('-' for stdout)");
  app.outputs({"-o"});
  return app.run(argc, argv, [&] {
    if (sunlit.size() != shady.size()) throw UsageError("give one --shady region for each --sunlit region");
    const auto frame = scene.read_frame();
    const std::optional<io::View> view = scene.read_view();
    if (view->image.empty()) fail(scene.views_path, view->name, "the view has no image");
    // The model is linear in light: undo a photo's sRGB encoding (8-bit files), leave radiances as they are.
    bool linearize = false;
    const Image<float> image = io::read_image_linear(view->image, encoding, &linearize);
    const auto loaded = scene.read_mesh();
    const auto sensor = sensor::make_sensor(*view, frame);
    const Eigen::Vector3d toward_sun = scene.toward_sun_for(*view, frame);
    const Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
    const double cos_theta1 = up.dot(toward_sun);
    std::vector<light::SamplePair> pairs;
    std::string source = "regions";
    if (!sunlit.empty()) {
      for (std::size_t i = 0; i < sunlit.size(); ++i)
        pairs.push_back(light::pair_from_regions(image, sunlit[i], shady[i]));
    } else {
      source = "item and shadow buffers";
      const auto shadow = shadow::render_shadow_buffer(*loaded->scene, *sensor, toward_sun);
      pairs = light::sample_pairs(image, loaded->mesh, shadow, up, options);
    }
    const auto model = light::fit_light(pairs, cos_theta1, options);
    nlohmann::json j = model.to_json();
    j["view"] = view->name;
    j["linearized_srgb"] = linearize;
    j["pairs_from"] = source;
    j["toward_sun"] = {toward_sun.x(), toward_sun.y(), toward_sun.z()};
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& p : pairs) samples.push_back({{"x", p.x}, {"y", p.y}, {"sun", p.sun}, {"shade", p.shade}});
    j["samples"] = samples;
    for (const auto& c : model.channels)
      if (c.a > 0.95) log("a = " + std::to_string(c.a) + ": overcast or no real shadow; b is small and the albedo is I / a");
    TextOutput out(output);
    out.stream() << j.dump(2) << '\n';
    out.commit();
  });
}
