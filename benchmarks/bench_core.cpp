// umbra-bench: error against run time for the geometric core, as JSON lines on stdout.
//   item buffer: Embree 16-ray packets against one ray at a time (ratio in the same process);
//   supersampling: k x k against a dense reference (pixels whose face differs) and time;
//   adaptive item buffers: k x k only where faces meet, against the same reference;
//   cameras: ray() cost, Newton iterations and round-trip error per model;
//   renderer: k x k and adaptive supersampling against a 32x32 reference (bench_render.cpp, built scene only);
//   pushbroom sensors and RPC fits (bench_sensor.cpp); lens undistortion and RPC localization against their
//   tolerance (bench_solvers.cpp).
// Without --views/--mesh it runs on a scene it builds (boxes on a subdivided ground), so it always runs.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "common/tool_app.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "mesh/box.hpp"
#include "raycast/item_buffer.hpp"

namespace umbra::bench {
void bench_render_supersampling(const raycast::Scene& scene);
void bench_pushbroom(const raycast::Scene& scene);
}

namespace {

using namespace umbra;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


mesh::TriangleMesh built_scene() {
  mesh::TriangleMesh m;
  constexpr int n = 200;  // ground grid: 80,000 triangles
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-20 + 40.0 * i / n, -20 + 40.0 * j / n, 0.02 * std::sin(i * 0.7) * std::cos(j * 0.3));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 1, d = c + 1;
      m.faces.push_back({a, b, d});
      m.faces.push_back({a, d, c});
    }
  for (int k = 0; k < 25; ++k) mesh::add_box(m, {-12.0 + 5 * (k % 5), -12.0 + 5 * (k / 5), 0}, {-9.5 + 5 * (k % 5), -10.0 + 5 * (k / 5), 1.0 + k % 4});
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
  return m;
}

io::View built_view() {
  io::View v{"built", "", camera::Camera(camera::Model::OpenCV, 1280, 960, {1100, 1100, 640, 480, -0.2, 0.05, 0.001, -0.001}), {}, {}, {0, 0}, {}, std::nullopt};
  const Eigen::Vector3d eye(-25, -25, 15), target(0, 0, 0);
  const Eigen::Vector3d z = (target - eye).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y = z.cross(x);
  Eigen::Matrix3d r;
  r << x.transpose(), y.transpose(), z.transpose();
  v.cam_from_world = {Eigen::Quaterniond(r), -(r * eye)};
  return v;
}

double differing_fraction(const Image<std::uint32_t>& a, const Image<std::uint32_t>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] != b.pixels[i];
  return double(n) / double(a.pixels.size());
}

void bench_cameras() {
  struct Case { const char* name; camera::Model model; std::vector<double> params; };
  const std::vector<Case> cases = {
      {"PINHOLE", camera::Model::Pinhole, {800, 820, 500, 400}},
      {"SIMPLE_RADIAL", camera::Model::SimpleRadial, {800, 500, 400, -0.1}},
      {"OPENCV", camera::Model::OpenCV, {800, 810, 500, 400, -0.247, 0.294, 0.0015, -0.0041}},
      {"FULL_OPENCV", camera::Model::FullOpenCV, {800, 810, 500, 400, -0.2, 0.05, 0.001, -0.002, 0.01, 0.1, 0.01, 0.001}},
      {"OPENCV_FISHEYE", camera::Model::OpenCVFisheye, {400, 400, 500, 400, 0.05, -0.01, 0.002, -0.0005}},
      {"FOV", camera::Model::FOV, {800, 810, 500, 400, 0.8}},
      {"THIN_PRISM_FISHEYE", camera::Model::ThinPrismFisheye, {400, 410, 500, 400, 0.05, -0.01, 0.001, -0.001, 0.002, -0.0005, 0.001, 0.0005}},
  };
  for (const auto& c : cases) {
    const camera::Camera cam(c.model, 1000, 800, c.params);
    std::size_t rays = 0, iterations = 0;
    double worst = 0;
    const auto t0 = Clock::now();
    for (int y = 0; y < 800; y += 2)
      for (int x = 0; x < 1000; x += 2) {
        const auto report = cam.ray_report(camera::pixel_center(x, y));
        if (!report) continue;
        ++rays;
        iterations += std::size_t(report->iterations);
        const auto back = cam.project(report->direction);
        if (back) worst = std::max(worst, (*back - camera::pixel_center(x, y)).norm());
      }
    const double elapsed = seconds_since(t0);
    std::cout << nlohmann::json{{"bench", "camera_ray"}, {"model", c.name}, {"rays", rays},
                                {"ns_per_ray_and_projection", 1e9 * elapsed / double(rays)},
                                {"mean_iterations", double(iterations) / double(rays)}, {"max_round_trip_px", worst}}
                     .dump()
              << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  umbra::cli::ToolApp app("umbra-bench",
                   "Prints error against run time for item buffers and cameras (JSON lines). Ratios are against a baseline run\n"
                   "in the same process.");
  app.example("umbra-bench --reference-k 2 --repeat 1");
  std::string views_path, mesh_path, only_view;
  int reference_k = 7, repeat = 2;
  app.add_option("--views", views_path, "views file (default: a built scene)");
  app.add_option("--mesh", mesh_path, "mesh (needed with --views)");
  app.add_option("--view", only_view, "view name (default: the first)");
  app.add_option("--reference-k", reference_k, "supersampling of the reference item buffer")->check(cli::Range(2, 16));
  app.add_option("--repeat", repeat, "timed runs per setting (the fastest is reported)")->check(cli::Range(1, 20));
  return app.run(argc, argv, [&] {
    if (views_path.empty() != mesh_path.empty()) throw UsageError("--views and --mesh go together");
    mesh::TriangleMesh mesh = mesh_path.empty() ? built_scene() : mesh::read_mesh(mesh_path);
    io::View view = built_view();
    if (!views_path.empty()) {
      const auto views = io::read_views(views_path);
      if (views.empty()) fail(views_path, "", "no views");
      view = views.front();
      if (!view.camera) fail(views_path, view.name, "the benchmark takes central cameras");
      for (const auto& v : views)
        if (v.name == only_view) view = v;
    }
    const raycast::Scene scene(mesh);
    auto timed = [&](const raycast::ItemBufferOptions& options) {
      raycast::ItemBuffer best;
      double fastest = 1e300;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = Clock::now();
        auto buffer = raycast::render_item_buffer(scene, *view.camera, view.cam_from_world, options);
        const double s = seconds_since(t0);
        if (s < fastest) { fastest = s; best = std::move(buffer); }
      }
      return std::make_pair(best, fastest);
    };
    const std::string scene_name = views_path.empty() ? "built" : view.name;
    raycast::ItemBufferOptions single;
    single.packets = false;
    const auto [baseline, baseline_s] = timed(single);
    const auto [packets, packets_s] = timed({});
    std::cout << nlohmann::json{{"bench", "item_buffer_packets"}, {"view", scene_name}, {"faces", mesh.num_faces()},
                                {"width", view.width()}, {"height", view.height()},
                                {"single_s", baseline_s}, {"packets_s", packets_s}, {"speedup", baseline_s / packets_s},
                                {"mrays_per_s", double(packets.rays) / packets_s / 1e6},
                                {"identical", differing_fraction(baseline.ids, packets.ids) == 0}}
                     .dump()
              << std::endl;
    raycast::ItemBufferOptions reference_options;
    reference_options.supersampling = reference_k;
    const auto reference = raycast::render_item_buffer(scene, *view.camera, view.cam_from_world, reference_options);
    for (int k = 1; k < reference_k; ++k) {
      raycast::ItemBufferOptions options;
      options.supersampling = k;
      const auto [buffer, s] = timed(options);
      std::cout << nlohmann::json{{"bench", "item_buffer_supersampling"}, {"view", scene_name}, {"k", k},
                                  {"reference_k", reference_k}, {"seconds", s}, {"time_ratio_to_k1", s / packets_s},
                                  {"pixels_differing_from_reference", differing_fraction(buffer.ids, reference.ids)}}
                       .dump()
                << std::endl;
    }
    raycast::ItemBufferOptions adaptive;
    adaptive.supersampling = reference_k;
    adaptive.adaptive = true;
    const auto [adaptive_buffer, adaptive_s] = timed(adaptive);
    std::cout << nlohmann::json{{"bench", "item_buffer_adaptive"}, {"view", scene_name}, {"k", reference_k},
                                {"seconds", adaptive_s}, {"time_ratio_to_k1", adaptive_s / packets_s},
                                {"rays_per_pixel", double(adaptive_buffer.rays) / (double(view.width()) * view.height())},
                                {"pixels_refined", adaptive_buffer.pixels_refined},
                                {"pixels_differing_from_reference", differing_fraction(adaptive_buffer.ids, reference.ids)}}
                     .dump()
              << std::endl;
    bench_cameras();
    if (views_path.empty()) bench::bench_render_supersampling(scene);
    bench::bench_pushbroom(scene);
  });
}
