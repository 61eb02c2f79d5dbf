// umbra-albedo: pseudo-albedo of a real image (shadows removed), with the paper's out-of-range filter.
#include <filesystem>
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "io/view_files.hpp"
#include "io/views.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-albedo",
                   "Removes the real shadows: A = I / (a + b·δ·cosθ) where lit, (I - u) / v in shade, per channel, from the\n"
                   "light file of umbra-fit-light and the view's shadow buffer; values outside the histogram's normal range\n"
                   "(model errors) are masked and filtered. Writes NAME.albedo.tif, NAME.albedo-filtered.tif,\n"
                   "NAME.out-of-range.png and previews NAME.original.png / NAME.albedo.png on one stretch. --check prints the\n"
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
  scene.add_view(app, false, "the view")->required();
  scene.add_mesh(app);
  scene.add_sun(app);
  scene.add_frame(app);
  app.add_option("--light", light_path, "light file (umbra-fit-light)")->required();
  app.add_option("--out-dir", out_dir, "output folder")->required();
  app.add_flag("--check", check, "report shaded against sunlit medians (JSON on stdout)");
  app.add_flag("--sky-view", sky_view, "scale the ambient light by the sky a tilted face sees, (1 + n·up) / 2");
  app.add_option("--ground", ground, "object id of the ground for --check");
  app.add_option("--object", object, "object id whose shaded and sunlit faces --check compares");
  app.outputs({"--out-dir"});
  return app.run(argc, argv, [&] {
    const auto frame = scene.read_frame();
    const light::LightModel model = light::LightModel::read(light_path);
    const std::optional<io::View> view = scene.read_view();
    // The model is linear in light: undo a photo's sRGB encoding (8-bit files), leave radiances as they are.
    bool linearize = false;
    const Image<float> image = io::read_image_linear(view->image, encoding, &linearize);
    const auto loaded = scene.read_mesh();
    const mesh::TriangleMesh& mesh = loaded->mesh;
    const auto sensor = sensor::make_sensor(*view, frame);
    shadow::ShadowOptions shadow_options;
    if (frame) shadow_options.up = frame->up();
    const auto shadow =
        shadow::render_shadow_buffer(*loaded->scene, *sensor, scene.toward_sun_for(*view, frame), shadow_options);
    const auto result = light::pseudo_albedo(image, shadow, model, sky_view);
    create_folders(out_dir);
    const io::ViewFiles files(out_dir, view->name);
    files.create_folder();
    std::vector<double> values(image.pixels.begin(), image.pixels.end());
    std::sort(values.begin(), values.end());
    // Photos keep their 0..1 range; radiances are stretched over their 0.5-99.5 percentiles.
    const double lo = linearize ? 0.0 : values[values.size() / 200];
    const double hi = linearize ? 1.0 : values[values.size() - 1 - values.size() / 200];
    io::write_image(files.albedo(), result.albedo);
    io::write_image(files.out_of_range(), result.out_of_range);
    io::write_image(files.original_preview(), preview(image, lo, hi, linearize));
    io::write_image(files.albedo_preview(), preview(result.filtered, lo, hi, linearize));
    // The filtered albedo last: umbra-render and the pipelines take it as the sign that the set is whole.
    io::write_image(files.albedo_filtered(), result.filtered);
    std::size_t rejected = 0;
    for (const auto m : result.out_of_range.pixels) rejected += m != 0;
    nlohmann::json line = {{"name", view->name}, {"sky_view", sky_view}, {"linearized_srgb", linearize}, {"normal_range", {result.low, result.high}},
                           {"out_of_range_px", rejected}, {"albedo", files.albedo()}};
    if (check) {
      const auto grey = io::to_gray(image);
      const auto c = light::check_albedo(grey, io::to_gray(result.albedo), mesh, shadow, std::uint32_t(ground), std::uint32_t(object));
      line["check"] = {
          {"ground_shadow_over_sun_original", c.ground_shadow_original / c.ground_sun_original},
          {"ground_shadow_over_sun_albedo", c.ground_shadow_albedo / c.ground_sun_albedo},
          {"faces_shaded_over_sunlit_original", c.faces_shaded_original / c.faces_sunlit_original},
          {"faces_shaded_over_sunlit_albedo", c.faces_shaded_albedo / c.faces_sunlit_albedo},
          {"medians", {{"ground_shadow", {c.ground_shadow_original, c.ground_shadow_albedo}},
                       {"ground_sun", {c.ground_sun_original, c.ground_sun_albedo}},
                       {"faces_shaded", {c.faces_shaded_original, c.faces_shaded_albedo}},
                       {"faces_sunlit", {c.faces_sunlit_original, c.faces_sunlit_albedo}}}},
          {"pixels", {c.ground_shadow_px, c.ground_sun_px, c.faces_shaded_px, c.faces_sunlit_px}}};
    }
    std::cout << line.dump() << std::endl;
  });
}
