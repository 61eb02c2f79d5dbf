// umbra-shadowbuf: the paper's shadow buffers (δ·cosθ, cast and attached shadow) of real or virtual views.
#include <filesystem>
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "io/view_files.hpp"
#include "io/views.hpp"
#include "shadow/shadow_check.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"
#include "io/image.hpp"

using namespace umbra;

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-shadowbuf",
                   "Per pixel of each view: δ·cosθ (float TIFF: 0 in shade, 1 where no model, else the cosine of the sun's\n"
                   "incidence), and cast and attached shadow masks (PNG). The sun comes from each view's utc_time at the\n"
                   "frame's origin (umbra-sun), or from --toward-sun / --sun. --compare checks the predicted cast shadow on an\n"
                   "object (the ground) against the image's dark region.");
  app.example("umbra-shadowbuf --views demo-out/views.jsonl --mesh demo-out/mesh.ply --sun demo-out/scene/sun.json \\\n"
              "      --out-dir demo-out/shadows");
  app.example("umbra-shadowbuf --views demo-out/giza-registered.jsonl --mesh demo-out/pyramid.ply --frame demo-out/pyramid-frame.json \\\n"
              "      --out-dir demo-out/giza-shadows --compare 0");
  std::string out_dir;
  cli::SceneOptions scene;
  double relative_offset = 1e-5;
  shadow::SunDisc sun_disc;
  int compare_object = -1;
  scene.add_views(app);
  scene.add_mesh(app);
  scene.add_frame(app);
  app.add_option("--out-dir", out_dir, "folder for NAME.shadow.tif, NAME.cast.png, NAME.attached.png")->required();
  scene.add_view(app, true);
  scene.add_sun(app);
  app.add_option("--offset", relative_offset, "shadow-ray offset relative to the scene's extent")->check(cli::Range(1e-9, 1e-2));
  cli::add_sun_disc(app, sun_disc);
  app.add_option("--compare", compare_object, "object id whose cast shadow is compared with the image's dark region");
  app.output_folders({"--out-dir"});
  return app.run(argc, argv, [&] {
    using namespace umbra;
    const auto frame = scene.read_frame();
    const auto loaded = scene.read_mesh();
    const mesh::TriangleMesh& mesh = loaded->mesh;
    const auto views = scene.read_views();
    OutputNames names;  // every file of the run claimed before the first is written
    for (const auto& view : views) {
      const io::ViewFiles files(out_dir, view.name);
      for (const auto& path : {files.shadow(), files.cast(), files.attached()}) files.claim(names, path);
    }
    create_folders(out_dir);
    Progress progress("shadow buffers", views.size(), "views");
    for (const auto& view : views) {
      const Eigen::Vector3d sun_direction = scene.toward_sun_for(view, frame);
      nlohmann::json line = {{"name", view.name}};
      if (!scene.sun_given())  // the time-based sun is in the ENU frame: report its azimuth and apparent elevation
        line["sun"] = {{"azimuth_deg", std::fmod(std::atan2(sun_direction.x(), sun_direction.y()) * 180 / M_PI + 360, 360)},
                       {"apparent_elevation_deg", std::asin(sun_direction.z()) * 180 / M_PI}};
      const auto sensor = sensor::make_sensor(view, frame);
      shadow::ShadowOptions options;
      options.relative_offset = relative_offset;
      options.sun_disc = sun_disc;
      const auto buffer = shadow::render_shadow_buffer(*loaded->scene, *sensor, sun_direction, options);
      const io::ViewFiles files(out_dir, view.name);
      files.create_folder();
      Image<std::uint8_t> cast(buffer.mask.width, buffer.mask.height, 1, 0), attached = cast;
      std::size_t counts[5] = {0, 0, 0, 0, 0};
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
      line["penumbra"] = counts[shadow::kPenumbra];
      line["shadow_rays"] = buffer.shadow_rays;
      line["offset"] = buffer.offset;
      line["seconds"] = buffer.seconds;
      if (compare_object >= 0) {
        if (view.image.empty()) fail(scene.views_path, view.name, "--compare needs the view's image");
        const auto image = io::to_gray(io::read_image_float(view.image));
        const auto a = shadow::compare_cast_shadow(image, mesh, buffer, std::uint32_t(compare_object));
        line["compare"] = {{"object", compare_object}, {"threshold", a.threshold}, {"predicted_px", a.predicted},
                           {"dark_px", a.dark}, {"both_px", a.both}, {"iou", a.iou},
                           {"window", {a.window[0], a.window[1], a.window[2], a.window[3]}}};
      }
      io::write_image(files.cast(), cast);
      io::write_image(files.attached(), attached);
      io::write_image(files.shadow(), buffer.delta_cos);  // the buffer last: it stands for the view's set being whole
      cli::print_line(line);
      progress.advance();
    }
  });
}
