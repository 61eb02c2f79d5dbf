// umbra-shadowbuf: the paper's shadow buffers (δ·cosθ, cast and attached shadow) of real or virtual views.
#include <filesystem>
#include <iostream>

#include "core/error.hpp"
#include "core/tool.hpp"
#include "io/views.hpp"
#include "shadow/shadow_check.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Per pixel of each view: δ·cosθ (float TIFF: 0 in shade, 1 where no model, else the cosine of the sun's\n"
      "incidence), and cast and attached shadow masks (PNG). The sun comes from each view's utc_time at the\n"
      "frame's origin (umbra-sun), or from --toward-sun. --compare checks the predicted cast shadow on an object\n"
      "(the ground) against the image's dark region. Example:\n"
      "  umbra-shadowbuf --views registered.jsonl --mesh pyramid.ply --frame frame.json --out-dir shadows --compare 0",
      "umbra-shadowbuf"};
  std::string views_path, mesh_path, frame_path, out_dir, only_view;
  std::vector<double> toward;
  double relative_offset = 1e-5;
  int compare_object = -1;
  app.add_option("--views", views_path, "views file")->required();
  app.add_option("--mesh", mesh_path, "the model")->required();
  app.add_option("--frame", frame_path, "the scene's frame file");
  app.add_option("--out-dir", out_dir, "folder for NAME.shadow.tif, NAME.cast.png, NAME.attached.png")->required();
  app.add_option("--view", only_view, "only this view");
  app.add_option("--toward-sun", toward, "direction toward the sun in the frame (x y z), instead of the time")->expected(3);
  app.add_option("--offset", relative_offset, "shadow-ray offset relative to the scene's extent")->check(CLI::Range(1e-9, 1e-2));
  app.add_option("--compare", compare_object, "object id whose cast shadow is compared with the image's dark region");
  return umbra::run_tool(app, argc, argv, [&] {
    using namespace umbra;
    std::optional<geo::Frame> frame;
    if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    std::filesystem::create_directories(out_dir);
    bool any = false;
    for (const auto& view : io::read_views(views_path)) {
      if (!only_view.empty() && view.name != only_view) continue;
      any = true;
      const Eigen::Vector3d sun_direction = sun::toward_sun_given_or_of_view(toward, view.name, view.utc_time, frame);
      nlohmann::json line = {{"name", view.name}};
      if (toward.empty())  // the time-based sun is in the ENU frame: report its azimuth and apparent elevation
        line["sun"] = {{"azimuth_deg", std::fmod(std::atan2(sun_direction.x(), sun_direction.y()) * 180 / M_PI + 360, 360)},
                       {"apparent_elevation_deg", std::asin(sun_direction.z()) * 180 / M_PI}};
      const auto sensor = sensor::make_sensor(view, frame);
      shadow::ShadowOptions options;
      options.relative_offset = relative_offset;
      const auto buffer = shadow::render_shadow_buffer(scene, *sensor, sun_direction, options);
      const std::string base = out_dir + "/" + std::filesystem::path(view.name).stem().string();
      io::Image<std::uint8_t> cast(buffer.mask.width, buffer.mask.height, 1, 0), attached = cast;
      std::size_t counts[4] = {0, 0, 0, 0};
      for (std::size_t i = 0; i < buffer.mask.pixels.size(); ++i) {
        cast.pixels[i] = buffer.mask.pixels[i] == shadow::kCast ? 255 : 0;
        attached.pixels[i] = buffer.mask.pixels[i] == shadow::kAttached ? 255 : 0;
        ++counts[buffer.mask.pixels[i]];
      }
      line["toward_sun"] = {sun_direction.x(), sun_direction.y(), sun_direction.z()};
      line["lit"] = counts[shadow::kLit];
      line["attached"] = counts[shadow::kAttached];
      line["cast"] = counts[shadow::kCast];
      line["no_model"] = counts[shadow::kNoModel];
      line["shadow_rays"] = buffer.shadow_rays;
      line["offset"] = buffer.offset;
      line["seconds"] = buffer.seconds;
      if (compare_object >= 0) {
        if (view.image.empty()) fail(views_path, view.name, "--compare needs the view's image");
        const auto image = io::to_gray(io::read_image_float(view.image));
        const auto a = shadow::compare_cast_shadow(image, mesh, buffer, std::uint32_t(compare_object));
        line["compare"] = {{"object", compare_object}, {"threshold", a.threshold}, {"predicted_px", a.predicted},
                           {"dark_px", a.dark}, {"both_px", a.both}, {"iou", a.iou},
                           {"window", {a.window[0], a.window[1], a.window[2], a.window[3]}}};
      }
      io::write_image(base + ".shadow.tif", buffer.delta_cos);
      io::write_image(base + ".cast.png", cast);
      io::write_image(base + ".attached.png", attached);
      std::cout << line.dump() << std::endl;
    }
    if (!any) fail(views_path, "", only_view.empty() ? "no views" : "no view named '" + only_view + "'");
  });
}
