// umbra-fit-light: the lighting coefficients a, b (sunlit) and u, v (shady) of a real image.
#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/tool.hpp"
#include "io/views.hpp"
#include "light/light.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"

namespace {

using namespace umbra;

struct Box {
  int x0, y0, x1, y1;
};

Box parse_box(const std::string& text) {
  Box b{};
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &b.x0, &b.y0, &b.x1, &b.y1, &tail) != 4 || b.x1 <= b.x0 || b.y1 <= b.y0)
    throw Error("region '" + text + "': expected x0,y0,x1,y1 with x1 > x0 and y1 > y0 (pixels, x1 and y1 excluded)");
  return b;
}

std::vector<double> region_median(const io::Image<float>& image, const Box& b) {
  if (b.x0 < 0 || b.y0 < 0 || b.x1 > image.width || b.y1 > image.height)
    throw Error("region " + std::to_string(b.x0) + "," + std::to_string(b.y0) + "," + std::to_string(b.x1) + "," +
                std::to_string(b.y1) + " leaves the " + std::to_string(image.width) + "x" + std::to_string(image.height) + " image");
  std::vector<double> out;
  for (int c = 0; c < image.channels; ++c) {
    std::vector<double> v;
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x) v.push_back(image.at(x, y, c));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    out.push_back(v[v.size() / 2]);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Fits the paper's lighting coefficients per channel and writes the light file (JSON): a = I_shadow / I_sun\n"
      "and b = (1 - a) / cos(theta1) from sunlit/shady pairs of horizontal surfaces, u and v of the shady model\n"
      "I_shadow = u + v·A from pairs of different albedo. Pairs come from the image's item and shadow buffers\n"
      "(per near-horizontal face: its shady pixels and its sunlit pixels next to them, away from shadow edges), or\n"
      "from regions you give (--sunlit/--shady, one pair each; two pairs of different albedo also fit u and v). Example:\n"
      "  umbra-fit-light --views registered.jsonl --view img1.tif --mesh pyramid.ply --frame frame.json -o light1.json",
      "umbra-fit-light"};
  std::string encoding = "auto";
  std::string views_path, view_name, mesh_path, frame_path, output = "-";
  std::vector<std::string> sunlit, shady;
  light::FitOptions options;
  app.add_option("--views", views_path, "views file")->required();
  app.add_option("--encoding", encoding, "image values: auto (8-bit files are sRGB), srgb or linear")
      ->check(CLI::IsMember({"auto", "srgb", "linear"}));
  app.add_option("--view", view_name, "the view to fit")->required();
  app.add_option("--mesh", mesh_path, "the model")->required();
  std::vector<double> toward;
  app.add_option("--toward-sun", toward, "direction toward the sun in the frame (x y z), instead of the view's time")->expected(3);
  app.add_option("--frame", frame_path, "the scene's frame file (the sun comes from the view's time there)");
  app.add_option("--sunlit", sunlit, "sunlit region x0,y0,x1,y1 (pixels); repeat for a second pair");
  app.add_option("--shady", shady, "shady region of the same surface, x0,y0,x1,y1; one per --sunlit");
  app.add_option("--saturation", options.saturation, "image values at or above this are left out");
  app.add_option("--block", options.block, "one pair per face and image block of this size (textured surfaces); 0: per face")
      ->check(CLI::Range(0, 1024));
  app.add_option("--min-pixels", options.min_pixels, "sunlit and shady pixels a pair needs, each")->check(CLI::Range(1, 1000000));
  app.add_option("--band", options.band, "sunlit pixels within this many pixels of the shade pair with it")->check(CLI::Range(2, 500));
  app.add_option("--gap", options.boundary_gap, "pixels left out either side of shadow edges")->check(CLI::Range(0, 32));
  app.add_option("-o,--output", output, "light file ('-' for stdout)");
  return run_tool(app, argc, argv, [&] {
    if (sunlit.size() != shady.size()) throw Error("give one --shady region for each --sunlit region");
    std::optional<geo::Frame> frame;
    if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
    const std::optional<io::View> view = io::find_view(views_path, view_name);
    if (view->image.empty()) fail(views_path, view_name, "the view has no image");
    // The model is linear in light: undo a photo's sRGB encoding (8-bit files), leave radiances as they are.
    bool linearize = false;
    const io::Image<float> image = io::read_image_linear(view->image, encoding, &linearize);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    const auto sensor = sensor::make_sensor(*view, frame);
    const Eigen::Vector3d toward_sun = sun::toward_sun_given_or_of_view(toward, view->name, view->utc_time, frame);
    const Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
    const double cos_theta1 = up.dot(toward_sun);
    std::vector<light::SamplePair> pairs;
    std::string source = "regions";
    if (!sunlit.empty()) {
      for (std::size_t i = 0; i < sunlit.size(); ++i)
        pairs.push_back({region_median(image, parse_box(sunlit[i])), region_median(image, parse_box(shady[i])), 0, 0});
    } else {
      source = "item and shadow buffers";
      const auto shadow = shadow::render_shadow_buffer(scene, *sensor, toward_sun);
      pairs = light::sample_pairs(image, mesh, shadow, up, options);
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
