// The renderer's supersampling: error against a 32x32 reference, samples per pixel and time, for k x k and for
// adaptive sampling, on the benchmark scene textured from two views (sharp two-tone texture: boxes bright, ground
// dark, so that silhouettes alias).
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "synth/render.hpp"

namespace umbra::bench {

namespace {

std::unique_ptr<sensor::Sensor> looking_at(const Eigen::Vector3d& eye, int w, int h, double f) {
  const Eigen::Vector3d z = (Eigen::Vector3d::Zero() - eye).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized(),
                        y = z.cross(x);
  Eigen::Matrix3d r;
  r << x.transpose(), y.transpose(), z.transpose();
  return std::make_unique<sensor::CentralSensor>(camera::Camera(camera::Model::Pinhole, w, h, {f, f, w / 2.0, h / 2.0}),
                                                 Rigid3{Eigen::Quaterniond(r), -(r * eye)});
}

// The sharp two-tone texture: boxes bright, ground dark.
synth::Source source(const raycast::Scene& scene, std::unique_ptr<sensor::Sensor> sensor, const std::string& name) {
  return synth::textured_source(scene, std::move(sensor), name,
                                [](const Eigen::Vector3d& x) { return x.z() > 0.2 ? 0.9 : 0.2; });
}

}  // namespace

void bench_render_supersampling(const raycast::Scene& scene) {
  std::vector<synth::Source> sources;
  sources.push_back(source(scene, looking_at({-25, -25, 15}, 1280, 960, 1100), "a"));
  sources.push_back(source(scene, looking_at({25, -22, 14}, 1280, 960, 1100), "b"));
  const auto set = synth::all_of(sources);
  const auto defaults = synth::face_defaults(set, scene.mesh().num_faces());
  const auto target = looking_at({-5, -30, 12}, 320, 240, 300);
  synth::RenderOptions options;
  options.supersampling = 32;
  const auto reference = synth::render_view(scene, *target, set, defaults, options);
  const double pixels = double(target->width()) * target->height();
  auto report = [&](const std::string& mode, int k, const synth::RenderResult& r) {
    double sum = 0;
    for (std::size_t i = 0; i < r.image.pixels.size(); ++i) sum += std::abs(r.image.pixels[i] - reference.image.pixels[i]);
    std::cout << nlohmann::json{{"bench", "render_supersampling"}, {"mode", mode}, {"k", k},
                                {"mean_abs_error_vs_32x32", sum / r.image.pixels.size()},
                                {"samples_per_pixel", r.rays / pixels}, {"seconds", r.seconds},
                                {"time_ratio_to_reference", r.seconds / reference.seconds},
                                {"pixels_refined", r.pixels_refined}}
                     .dump()
              << std::endl;
  };
  for (const int k : {1, 2, 3, 4, 8, 16}) {
    options.supersampling = k;
    report("uniform", k, synth::render_view(scene, *target, set, defaults, options));
  }
  options.adaptive = true;
  for (const int k : {4, 8, 16, 32}) {
    options.supersampling = k;
    report("adaptive", k, synth::render_view(scene, *target, set, defaults, options));
  }
}

}  // namespace umbra::bench
