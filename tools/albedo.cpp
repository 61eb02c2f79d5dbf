// umbra-albedo: pseudo-albedo of a real image (shadows removed), with the paper's out-of-range filter.
#include <filesystem>
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "io/view_files.hpp"
#include "io/views.hpp"
#include "light/scene_albedo.hpp"
#include "light/light.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"
#include "io/image.hpp"

namespace {

using namespace umbra;

// 8-bit preview with a fixed stretch, so that the original and the albedo compare by eye; sRGB-encoded again
// when the source was a photo, so that it looks like one.
Image<std::uint8_t> preview(const Image<float>& image, double lo, double hi, bool srgb) {
  Image<std::uint8_t> out(image.width, image.height, image.channels);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    double v = std::isfinite(image.pixels[i]) ? std::clamp((image.pixels[i] - lo) / (hi - lo), 0.0, 1.0) : 0;
    if (srgb) v = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
    out.pixels[i] = std::uint8_t(std::lround(255 * v));
  }
  return out;
}

// The files of one view's albedo, the filtered albedo last: umbra-render and the pipelines take it as the sign
// that the set is whole. Returns the view's report line.
nlohmann::json write_albedo(const std::string& out_dir, const std::string& name, const Image<float>& image, bool linearized,
                            const light::AlbedoResult& result, const light::PixelTerms& terms, const light::LightModel& model) {
  const io::ViewFiles files(out_dir, name);
  files.create_folder();
  std::vector<double> values(image.pixels.begin(), image.pixels.end());
  std::sort(values.begin(), values.end());
  // Photos keep their 0..1 range; radiances are stretched over their 0.5-99.5 percentiles.
  const double lo = linearized ? 0.0 : values[values.size() / 200];
  const double hi = linearized ? 1.0 : values[values.size() - 1 - values.size() / 200];
  io::write_image(files.albedo(), result.albedo);
  io::write_image(files.out_of_range(), result.out_of_range);
  if (!terms.visibility.pixels.empty()) io::write_image(files.sky_visibility(), terms.visibility);
  if (!terms.from_sky.pixels.empty()) {
    Image<float> bounced(image.width, image.height, terms.from_sky.channels, 0.0f);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < bounced.channels; ++c)
          bounced.at(x, y, c) = float(terms.bounce_at(x, y, c, model.channels[model.channels.size() == 1 ? 0 : std::size_t(c)]));
    io::write_image(files.bounced(), bounced);
  }
  // A reflectance previews on 0..1 whatever the image's range.
  const bool reflectance = !model.terms.white.empty();
  io::write_image(files.original_preview(), preview(image, lo, hi, linearized));
  io::write_image(files.albedo_preview(), reflectance ? preview(result.filtered, 0, 1, true) : preview(result.filtered, lo, hi, linearized));
  io::write_image(files.albedo_filtered(), result.filtered);
  std::size_t rejected = 0;
  for (const auto m : result.out_of_range.pixels) rejected += m != 0;
  return {{"name", name}, {"reflectance", reflectance}, {"linearized_srgb", linearized},
          {"normal_range", {result.low, result.high}}, {"out_of_range_px", rejected}, {"albedo", files.albedo()}};
}

nlohmann::json check_json(const Image<float>& image, const light::AlbedoResult& result, const mesh::TriangleMesh& mesh,
                          const shadow::ShadowBuffer& shadow, int ground, int object) {
  const auto grey = io::to_gray(image);
  const auto c = light::check_albedo(grey, io::to_gray(result.albedo), mesh, shadow, std::uint32_t(ground), std::uint32_t(object));
  return {{"ground_shadow_over_sun_original", c.ground_shadow_original / c.ground_sun_original},
          {"ground_shadow_over_sun_albedo", c.ground_shadow_albedo / c.ground_sun_albedo},
          {"faces_shaded_over_sunlit_original", c.faces_shaded_original / c.faces_sunlit_original},
          {"faces_shaded_over_sunlit_albedo", c.faces_shaded_albedo / c.faces_sunlit_albedo},
          {"medians", {{"ground_shadow", {c.ground_shadow_original, c.ground_shadow_albedo}},
                       {"ground_sun", {c.ground_sun_original, c.ground_sun_albedo}},
                       {"faces_shaded", {c.faces_shaded_original, c.faces_shaded_albedo}},
                       {"faces_sunlit", {c.faces_sunlit_original, c.faces_sunlit_albedo}}}},
          {"pixels", {c.ground_shadow_px, c.ground_sun_px, c.faces_shaded_px, c.faces_sunlit_px}}};
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-albedo",
                   "Removes the real shadows: A = I / (a + b·δ·cosθ) where lit, (I - u) / v in shade, per channel, from the\n"
                   "light file of umbra-fit-light and the view's shadow buffer; values outside the histogram's normal range\n"
                   "(model errors) are masked and filtered. Writes NAME.albedo.tif, NAME.albedo-filtered.tif,\n"
                   "NAME.out-of-range.png and previews NAME.original.png / NAME.albedo.png on one stretch; with the light's terms\n"
                   "beyond the paper's, NAME.sky.tif (sky visibility V) and NAME.bounced.tif (bounced light B). --check prints the\n"
                   "medians of shaded and sunlit ground and faces before and after.");
  app.example("umbra-albedo --views demo-out/views.jsonl --view view2.png --mesh demo-out/mesh.ply --sun demo-out/scene/sun.json \\\n"
              "      --light demo-out/light.json --out-dir demo-out/albedo");
  std::string encoding = "auto";
  std::string light_path, out_dir;
  cli::SceneOptions scene;
  bool check = false, sky_view = false;
  int ground = 0, object = 1;
  scene.add_views(app);
  app.add_option("--encoding", encoding, "image values: auto (8-bit files are sRGB), srgb or linear")
      ->check(cli::IsMember({"auto", "srgb", "linear"}));
  scene.add_view(app, true, "a view; several: one albedo of the scene, each wall's reflectance from every view that\n"
                 "sees it (one sun)")->required();
  scene.add_mesh(app);
  scene.add_sun(app);
  scene.add_frame(app);
  app.add_option("--light", light_path, "light file (umbra-fit-light)")->required();
  app.add_option("--out-dir", out_dir, "output folder")->required();
  app.add_flag("--check", check, "report shaded against sunlit medians (JSON on stdout)");
  app.add_flag("--sky-view", sky_view, "scale the ambient light by the sky a tilted face sees, (1 + n·up) / 2 (the light\n"
               "file's sky term \"up\"; a light file fitted with another sky term keeps its own)");
  light::AlbedoRounds rounds;
  app.add_option("--rounds", rounds.most, "bounced light: the albedo and the light bounced off it alternate (damped) until\n"
                 "a round changes the albedo by at most 0.1% (90th percentile), this many times at most")
      ->check(cli::Range(1, 20));
  cli::add_sky_cache(app, rounds.sky_cache);
  app.add_option("--ground", ground, "object id of the ground for --check");
  app.add_option("--object", object, "object id whose shaded and sunlit faces --check compares");
  app.output_folders({"--out-dir"});
  return app.run(argc, argv, [&] {
    const auto frame = scene.read_frame();
    light::LightModel model = light::LightModel::read(light_path);
    if (sky_view && model.terms.sky == "none") model.terms.sky = "up";
    const std::vector<io::View> views = scene.read_views();
    // The model is linear in light: undo a photo's sRGB encoding (8-bit files), leave radiances as they are.
    std::vector<Image<float>> images;
    std::vector<std::uint8_t> linearized;
    std::vector<std::unique_ptr<sensor::Sensor>> sensors;
    const Eigen::Vector3d toward_sun = scene.toward_sun_for(views.front(), frame);
    for (const auto& view : views) {
      if (view.image.empty()) fail(scene.views_path, view.name, "the view has no image");
      bool linearize = false;
      images.push_back(io::read_image_linear(view.image, encoding, &linearize));
      linearized.push_back(linearize);
      const std::size_t light_channels = model.channels.size();
      if (light_channels != 1 && light_channels != std::size_t(images.back().channels))
        fail(light_path, "", "has " + std::to_string(light_channels) + " channels, the image " + view.image + " " +
                                 std::to_string(images.back().channels) + ": fit the light on images like these");
      sensors.push_back(sensor::make_sensor(view, frame));
      if (scene.toward_sun_for(view, frame).dot(toward_sun) < std::cos(M_PI / 180))
        fail(scene.views_path, view.name, "its sun is more than 1 degree from " + views.front().name +
                                              "'s: run the views under different suns apart");
    }
    const auto loaded = scene.read_mesh();
    std::vector<light::AlbedoImage> inputs;
    for (std::size_t k = 0; k < views.size(); ++k) inputs.push_back({&images[k], sensors[k].get()});
    const Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
    const auto done = light::albedo_in_scene(*loaded->scene, inputs, toward_sun, up, model, rounds);
    if (!done.converged)
      umbra::log("warning: the albedo and its bounced light had not settled after " + std::to_string(rounds.most) +
          " rounds (the last changed the albedo by " + std::to_string(done.round_change.back()) + "): more --rounds");
    create_folders(out_dir);
    for (std::size_t k = 0; k < views.size(); ++k) {
      nlohmann::json line = write_albedo(out_dir, views[k].name, images[k], linearized[k], done.results[k], done.terms[k], model);
      line["sky_view"] = sky_view;
      line["terms"] = done.environment;
      line["rounds"] = done.round_change;
      line["rounds_converged"] = done.converged;
      if (check) line["check"] = check_json(images[k], done.results[k], loaded->mesh, done.shadows[k], ground, object);
      std::cout << line.dump() << std::endl;
    }
  });
}
