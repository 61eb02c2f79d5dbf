// umbra-fit-light: the lighting coefficients a, b (sunlit) and u, v (shady) of a real image.
#include <charconv>
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "io/views.hpp"
#include "light/light.hpp"
#include "light/scene_fit.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"
#include "io/image.hpp"

using namespace umbra;

namespace {

int gap_pixels(const std::string& text) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < 0 || value > 32)
    throw UsageError("--gap " + text + ": expected auto, measure or a whole number of pixels in [0, 32]");
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-fit-light",
                   "Fits the paper's lighting coefficients per channel and writes the light file (JSON): a = I_shadow / I_sun\n"
                   "and b = (1 - a) / cos(theta1) from sunlit/shady pairs of horizontal surfaces, u and v of the shady model\n"
                   "I_shadow = u + v·A from pairs of different albedo. Pairs come from the image's item and shadow buffers\n"
                   "(per near-horizontal face: its shady pixels and its sunlit pixels next to them, away from shadow edges), or\n"
                   "from regions you give (--sunlit/--shady, one pair each; two pairs of different albedo also fit u and v).\n"
                   "With --bounces the white level is found from the images unless given (--white; docs/light.md): the light\n"
                   "file's white_fit holds it, its uncertainty per channel, and whether the pairs determine it.");
  app.example("umbra-fit-light --views demo-out/views.jsonl --view view2.png --mesh demo-out/mesh.ply \\\n"
              "      --sun demo-out/scene/sun.json -o demo-out/light.json");
  std::string encoding = "auto";
  std::string output = "-";
  cli::SceneOptions scene;
  std::vector<std::string> sunlit, shady;
  light::FitOptions options;
  scene.add_views(app);
  app.add_option("--encoding", encoding, "image values: auto (8-bit files are sRGB), srgb or linear")
      ->check(cli::IsMember({"auto", "srgb", "linear"}));
  scene.add_view(app, true, "a view to fit; several: one fit over all their pairs (one scene, one sun)")->required();
  scene.add_mesh(app);
  scene.add_sun(app);
  scene.add_frame(app, "the scene's frame file (the sun comes from the view's time there)");
  auto* sunlit_opt = app.add_option("--sunlit", sunlit, "sunlit region x0,y0,x1,y1 (pixels); repeat for a second pair");
  auto* shady_opt = app.add_option("--shady", shady, "shady region of the same surface, x0,y0,x1,y1; one per --sunlit");
  sunlit_opt->needs(shady_opt);
  shady_opt->needs(sunlit_opt);
  app.add_option("--saturation", options.saturation, "image values at or above this are left out");
  auto* block_opt = app.add_option("--block", options.block, "one pair per face and image block of this size (textured\n"
                                   "surfaces); 0: per face. Default: 12 for edge pairs, 0 for region pairs")
                        ->check(cli::Range(0, 1024));
  auto* min_pixels_opt = app.add_option("--min-pixels", options.min_pixels, "sunlit and shady pixels a pair needs, each.\n"
                                        "Default: 8 for edge pairs, 50 for region pairs")->check(cli::Range(1, 1000000));
  std::string pairing = "auto";
  app.add_option("--pairs", pairing, "region (a face's shady pixels against its sunlit pixels near them: one albedo per\n"
                 "surface), edge (each shady pixel against the sunlit one nearest across the shadow's edge: textured ground)\n"
                 "or auto: edge where the light has sky or bounce terms (they light each pixel as it stands), region for\n"
                 "the paper's model (one ambient term for the whole shade, which region pairs average over)")
      ->check(cli::IsMember({"auto", "region", "edge"}));
  app.add_option("--band", options.band, "region: sunlit pixels this near the shade pair with it (0: 20); edge: the farthest\n"
                 "a shady pixel's sunlit partner may be (0: 2 x gap + 3)")->check(cli::Range(0, 500));
  std::string gap = "auto";
  app.add_option("--gap", gap, "pixels left out either side of shadow edges; auto: 2 for edge pairs, 4 for region pairs;\n"
                 "measure: as wide as each image's own edges are (the light file's shadow_edges)");
  light::SceneFitOptions scene_fit;
  auto& terms = scene_fit.terms;
  app.add_option("--sky", terms.sky, "the sky a point sees: none (the paper), up ((1 + n·up)/2) or rays (ray cast)")
      ->check(cli::IsMember({"none", "up", "rays"}));
  app.add_option("--bounces", terms.bounces, "bounces of light off the model (0: none)")->check(cli::Range(0, 64));
  app.add_option("--sky-rays", terms.rays, "rays per surface sample where the sky is partly hidden")->check(cli::Range(1, 65536));
  app.add_option("--sky-spacing", terms.spacing, "surface samples this far apart (scene units; 0: about --sky-samples of them)")
      ->check(cli::NonNegativeNumber);
  app.add_option("--sky-samples", terms.target_samples, "surface samples over the model when --sky-spacing is 0")
      ->check(cli::Range(1, 100000000));
  std::vector<std::string> white;
  app.add_option("--white", white,
                 "the white level: the image value of a white surface lit as sunlit open flat ground, (E_sun·cosθ1 + E_sky)/π\n"
                 "times the camera's gain; the albedo is then a reflectance. One number or one per channel; or fit (from the\n"
                 "bounced light: the default with --bounces), ground:R (the sunlit ground's median is reflectance R) or\n"
                 "region:VIEW:x0,y0,x1,y1:R (that region of VIEW is)");
  // The real sun's disc by default: its soft shadow edges won over the paper's point on the light reference's
  // family, for every model (docs/light.md).
  terms.sun_disc.diameter_deg = shadow::kRealSunDiameterDeg;
  cli::add_sun_disc(app, terms.sun_disc);
  cli::add_sky_cache(app, scene_fit.sky_cache);
  app.add_option("--rounds", scene_fit.rounds, "bounces: fits with bounced light after the first")->check(cli::Range(0, 20));
  app.add_option("-o,--output", output, "light file ('-' for stdout)");
  app.outputs({"-o"});
  return app.run(argc, argv, [&] {
    if (sunlit.size() != shady.size()) throw UsageError("give one --shady region for each --sunlit region");
    const bool terms_light_pixels = terms.sky != "none" || terms.bounces > 0;
    options.pairing = pairing == "edge" || (pairing == "auto" && terms_light_pixels) ? light::Pairing::Edge : light::Pairing::Region;
    // Each pairing with the settings that win where it is the default (docs/light.md): edge pairs on the light
    // reference's scenes, region pairs (the paper's) on Giza's photos.
    const bool edge = options.pairing == light::Pairing::Edge;
    options.boundary_gap = gap == "measure" ? light::kAutoGap : gap == "auto" ? (edge ? 2 : 4) : gap_pixels(gap);
    if (!block_opt->count()) options.block = edge ? 12 : 0;
    if (!min_pixels_opt->count()) options.min_pixels = edge ? 8 : 50;
    scene_fit.white = light::WhiteSource::parse(white);
    terms.white = scene_fit.white.given;
    if (scene_fit.white.kind != light::WhiteSource::Kind::Given && terms.bounces == 0)
      throw UsageError("--white " + white.front() + ": only bounced light (--bounces) needs the white level found");
    if (terms.bounces > 0 && terms.sky == "none") terms.sky = "rays";  // bounced light without a sky would count it twice
    const auto frame = scene.read_frame();
    const std::vector<io::View> views = scene.read_views();
    if (!sunlit.empty() && views.size() != 1) throw UsageError("--sunlit/--shady regions are of one view: name one --view");
    const auto loaded = scene.read_mesh();
    // The model is linear in light: undo a photo's sRGB encoding (8-bit files), leave radiances as they are.
    bool linearize = false;
    std::vector<Image<float>> images;
    std::vector<std::unique_ptr<sensor::Sensor>> sensors;
    const Eigen::Vector3d toward_sun = scene.toward_sun_for(views.front(), frame);
    for (const auto& view : views) {
      if (view.image.empty()) fail(scene.views_path, view.name, "the view has no image");
      images.push_back(io::read_image_linear(view.image, encoding, &linearize));
      sensors.push_back(sensor::make_sensor(view, frame));
      if (scene.toward_sun_for(view, frame).dot(toward_sun) < std::cos(M_PI / 180))
        fail(scene.views_path, view.name, "its sun is more than 1 degree from " + views.front().name +
                                              "'s: fit views under different suns apart");
    }
    const Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
    nlohmann::json j;
    std::vector<light::SamplePair> pairs;
    if (!sunlit.empty()) {
      for (std::size_t i = 0; i < sunlit.size(); ++i) pairs.push_back(light::pair_from_regions(images[0], sunlit[i], shady[i]));
      auto model = light::fit_light(pairs, up.dot(toward_sun), options);
      model.terms = terms;
      j = model.to_json();
      j["pairs_from"] = "regions";
    } else {
      std::vector<light::FitImage> fit_images;
      for (std::size_t k = 0; k < images.size(); ++k) fit_images.push_back({&images[k], sensors[k].get(), views[k].name});
      scene_fit.fit = options;
      const auto fit = light::fit_light_in_scene(*loaded->scene, fit_images, toward_sun, up, scene_fit);
      pairs = fit.pairs;
      j = fit.model.to_json();
      j["pairs_from"] = "item and shadow buffers";
      j["rounds"] = fit.rounds;
      j["environment"] = fit.environment;
      if (!fit.white.is_null()) j["white_fit"] = fit.white;
      if (!fit.shadow_edges.empty()) j["shadow_edges"] = fit.shadow_edges;
    }
    j["view"] = views.front().name;
    nlohmann::json names = nlohmann::json::array();
    for (const auto& v : views) names.push_back(v.name);
    j["views"] = names;
    j["linearized_srgb"] = linearize;
    j["toward_sun"] = {toward_sun.x(), toward_sun.y(), toward_sun.z()};
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& p : pairs) {
      nlohmann::json sample = {{"x", p.x}, {"y", p.y}, {"sun", p.sun}, {"shade", p.shade}};
      if (terms.sky != "none") sample["visibility"] = {p.sun_visibility, p.shade_visibility};
      if (!p.shade_from_sky.empty())
        sample["bounced_per_unit_a_b"] = {{"sun", {p.sun_from_sky, p.sun_from_sun}}, {"shade", {p.shade_from_sky, p.shade_from_sun}}};
      samples.push_back(sample);
    }
    j["samples"] = samples;
    for (const auto& c : j["channels"])
      if (c["a"].get<double>() > 0.95) log("a = " + c["a"].dump() + ": overcast or no real shadow; b is small and the albedo is I / a");
    for (const auto& note : j["notes"]) log("light fit: " + note.get<std::string>());
    TextOutput out(output);
    out.stream() << j.dump(2) << '\n';
    out.commit();
  });
}
