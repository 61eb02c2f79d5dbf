// umbra-albedo: pseudo-albedo of a real image (shadows removed), with the paper's out-of-range filter.
#include <filesystem>
#include <iostream>

#include "core/error.hpp"
#include "core/tool.hpp"
#include "io/views.hpp"
#include "light/light.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"

namespace {

using namespace umbra;

// 8-bit preview with a fixed stretch, so that the original and the albedo compare by eye; sRGB-encoded again
// when the source was a photo, so that it looks like one.
io::Image<std::uint8_t> preview(const io::Image<float>& image, double lo, double hi, bool srgb) {
  io::Image<std::uint8_t> out(image.width, image.height, image.channels);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    double v = std::isfinite(image.pixels[i]) ? std::clamp((image.pixels[i] - lo) / (hi - lo), 0.0, 1.0) : 0;
    if (srgb) v = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
    out.pixels[i] = std::uint8_t(std::lround(255 * v));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Removes the real shadows: A = I / (a + b·δ·cosθ) where lit, (I - u) / v in shade, per channel, from the\n"
      "light file of umbra-fit-light and the view's shadow buffer; values outside the histogram's normal range\n"
      "(model errors) are masked and filtered. Writes NAME.albedo.tif, NAME.albedo-filtered.tif,\n"
      "NAME.out-of-range.png and previews NAME.original.png / NAME.albedo.png on one stretch. --check prints the\n"
      "medians of shaded and sunlit ground and faces before and after. Example:\n"
      "  umbra-albedo --views registered.jsonl --view img1.tif --mesh pyramid.ply --frame frame.json \\\n"
      "      --light light1.json --out-dir albedo --check",
      "umbra-albedo"};
  std::string encoding = "auto";
  std::string views_path, view_name, mesh_path, frame_path, light_path, out_dir;
  bool check = false, sky_view = false;
  int ground = 0, object = 1;
  app.add_option("--views", views_path, "views file")->required();
  app.add_option("--encoding", encoding, "image values: auto (8-bit files are sRGB), srgb or linear")
      ->check(CLI::IsMember({"auto", "srgb", "linear"}));
  app.add_option("--view", view_name, "the view")->required();
  app.add_option("--mesh", mesh_path, "the model")->required();
  std::vector<double> toward;
  app.add_option("--toward-sun", toward, "direction toward the sun in the frame (x y z), instead of the view's time")->expected(3);
  app.add_option("--frame", frame_path, "the scene's frame file");
  app.add_option("--light", light_path, "light file (umbra-fit-light)")->required();
  app.add_option("--out-dir", out_dir, "output folder")->required();
  app.add_flag("--check", check, "report shaded against sunlit medians (JSON on stdout)");
  app.add_flag("--sky-view", sky_view, "scale the ambient light by the sky a tilted face sees, (1 + n·up) / 2");
  app.add_option("--ground", ground, "object id of the ground for --check");
  app.add_option("--object", object, "object id whose shaded and sunlit faces --check compares");
  return run_tool(app, argc, argv, [&] {
    std::optional<geo::Frame> frame;
    if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
    const light::LightModel model = light::LightModel::read(light_path);
    const std::optional<io::View> view = io::find_view(views_path, view_name);
    // The model is linear in light: undo a photo's sRGB encoding (8-bit files), leave radiances as they are.
    bool linearize = false;
    const io::Image<float> image = io::read_image_linear(view->image, encoding, &linearize);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    const auto sensor = sensor::make_sensor(*view, frame);
    shadow::ShadowOptions shadow_options;
    if (frame) shadow_options.up = frame->up();
    const auto shadow =
        shadow::render_shadow_buffer(scene, *sensor, sun::toward_sun_given_or_of_view(toward, view->name, view->utc_time, frame), shadow_options);
    const auto result = light::pseudo_albedo(image, shadow, model, sky_view);
    std::filesystem::create_directories(out_dir);
    const std::string base = out_dir + "/" + std::filesystem::path(view->name).stem().string();
    std::vector<double> values(image.pixels.begin(), image.pixels.end());
    std::sort(values.begin(), values.end());
    // Photos keep their 0..1 range; radiances are stretched over their 0.5-99.5 percentiles.
    const double lo = linearize ? 0.0 : values[values.size() / 200];
    const double hi = linearize ? 1.0 : values[values.size() - 1 - values.size() / 200];
    io::write_image(base + ".albedo.tif", result.albedo);
    io::write_image(base + ".albedo-filtered.tif", result.filtered);
    io::write_image(base + ".out-of-range.png", result.out_of_range);
    io::write_image(base + ".original.png", preview(image, lo, hi, linearize));
    io::write_image(base + ".albedo.png", preview(result.filtered, lo, hi, linearize));
    std::size_t rejected = 0;
    for (const auto m : result.out_of_range.pixels) rejected += m != 0;
    nlohmann::json line = {{"name", view->name}, {"sky_view", sky_view}, {"linearized_srgb", linearize}, {"normal_range", {result.low, result.high}},
                           {"out_of_range_px", rejected}, {"albedo", base + ".albedo.tif"}};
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
